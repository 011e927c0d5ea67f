"""The fused multiply-add a b + c with one rounding, for compiled code.

numba has no ``math.fma`` before Python 3.13; :func:`fma` is LLVM's ``llvm.fma.f64``, which is
exact in every case (the processor's FMA instruction where it has one, the C library's
``fma`` where it has not), never the two roundings of ``a * b + c``.
"""

from __future__ import annotations

import llvmlite.ir as llvm_ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


@intrinsic
def fma(typingctx, a, b, c):
    """a b + c (float64) rounded once."""
    signature = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, sig, args):
        double = llvm_ir.DoubleType()
        function = cgutils.get_or_insert_function(
            builder.module, llvm_ir.FunctionType(double, [double, double, double]),
            "llvm.fma.f64")
        return builder.call(function, args)

    return signature, codegen
