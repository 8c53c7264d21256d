"""fpc-verify: check the force/position controller of the paper for a given robot and gain set.

Equation numbers such as ``(33)`` refer to ``shared/paper/force-position-controller.txt``.
"""

__version__ = "0.1.0"
