"""The version of foldfin (``foldfin.__version__``), recorded in results, stores and reports.

Layer 0: imports nothing.
"""

__version__ = "0.1.0"
