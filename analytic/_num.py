"""Small numeric helpers that keep one formula valid for Python floats and numpy arrays.

The DEM flow engine evaluates the flow forces once per time step on Python
floats, where a numpy ufunc costs about a microsecond of overhead per call;
the analytic curves evaluate the same formulas on arrays of Re*. Writing the
physics with arithmetic operators and taking trigonometric functions from here
serves both with one formula.
"""

import math

import numpy as np


def sin_cos(angle):
    """(sin, cos) of an angle: math for a scalar, numpy for an array.

    >>> sin_cos(0.0)
    (0.0, 1.0)
    >>> [round(float(v), 12) for v in sin_cos(np.array([math.pi / 2]))[0]]
    [1.0]
    """
    if isinstance(angle, (float, int)):
        return math.sin(angle), math.cos(angle)
    return np.sin(angle), np.cos(angle)
