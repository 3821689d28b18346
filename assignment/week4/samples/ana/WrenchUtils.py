"""The course's helpers for planar and spatial wrenches (week 4)."""

import numpy as np


def Rotx(angle):
    """The rotation by ``angle`` about x (3x3)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def Roty(angle):
    """The rotation by ``angle`` about y (3x3)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def Rotz(angle):
    """The rotation by ``angle`` about z (3x3)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def Rcross(p):
    """The cross-product matrix of p: Rcross(p) @ f == np.cross(p, f)."""
    return np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])


def Cartesmap(p):
    """The 6x3 map from a force applied at the point p to the wrench (f, p x f)."""
    return np.vstack([np.eye(3), Rcross(p)])


def PTrans(R, p):
    """The 4x4 homogeneous transform of rotation R and translation p."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T
