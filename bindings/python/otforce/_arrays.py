"""NumPy arrays in and out of the C ABI. Inputs that are already ndarrays must have the
right dtype, shape and memory layout - they are never silently copied or cast, so a
float32 or strided array is an error the caller sees. Lists and tuples are converted."""
from __future__ import annotations

import ctypes
from typing import Any

import numpy as np

c_double_p = ctypes.POINTER(ctypes.c_double)
c_int32_p = ctypes.POINTER(ctypes.c_int32)


def _checked(name: str, value: Any, dtype: Any) -> np.ndarray:
    if isinstance(value, np.ndarray):
        if value.dtype != dtype:
            raise TypeError(f"{name} has dtype {value.dtype}; it must be {np.dtype(dtype)}")
        if not value.flags.c_contiguous:
            raise ValueError(f"{name} is not C-contiguous; pass np.ascontiguousarray({name})")
        return value
    try:
        return np.asarray(value, dtype=dtype)
    except (TypeError, ValueError) as e:
        raise TypeError(f"{name} must be an array of numbers: {e}") from None


def vec3(name: str, value: Any) -> np.ndarray:
    """One point or vector: shape (3,) float64."""
    a = _checked(name, value, np.float64)
    if a.shape != (3,):
        raise ValueError(f"{name} has shape {a.shape}; it must be (3,)")
    return a


def points(name: str, value: Any) -> np.ndarray:
    """N points: shape (N, 3) float64, C-contiguous (x, y, z interleaved, as common.h)."""
    a = _checked(name, value, np.float64)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{name} has shape {a.shape}; it must be (N, 3)")
    return a


def vector(name: str, value: Any) -> np.ndarray:
    """A 1-D float64 array of any length."""
    a = _checked(name, value, np.float64)
    if a.ndim != 1:
        raise ValueError(f"{name} has shape {a.shape}; it must be one-dimensional")
    return a


def dptr(a: np.ndarray) -> Any:
    return a.ctypes.data_as(c_double_p)


def iptr(a: np.ndarray) -> Any:
    return a.ctypes.data_as(c_int32_p)


def int32_vector(name: str, value: Any) -> np.ndarray:
    """A 1-D int32 array of any length."""
    a = _checked(name, value, np.int32)
    if a.ndim != 1:
        raise ValueError(f"{name} has shape {a.shape}; it must be one-dimensional")
    return a


def same_length(*named: Any) -> None:
    """Arrays that the C call reads with one count must have one length."""
    lengths = {n: len(a) for n, a in named}
    if len(set(lengths.values())) > 1:
        raise ValueError("these arrays must have one length: " +
                         ", ".join(f"{n} has {k}" for n, k in lengths.items()))
