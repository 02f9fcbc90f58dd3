"""planexec: declarative task plans with explicit failure handling for a simulated
1972 Stanford hand-eye robot (A. Gill's visual-feedback thesis)."""

__version__ = "0.1.0"
