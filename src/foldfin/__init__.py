"""foldfin: simulate, identify and design robotic fish with rowing, folding pectoral fins."""

__version__ = "0.1.0"
