"""The two operations of ``scipy.signal`` the DMP rollouts use, in numpy and ``scipy.linalg``, to scipy's bits.

Importing ``scipy.signal`` takes about a second (it parses the numpydoc of each of its functions at import), which
every process that builds a policy paid: each command line start, each sweep worker. These two functions perform
the same floating-point operations in the same order as scipy 1.17's, so the rollouts keep their bits
(``tests/test_linear_filter.py`` compares them with ``scipy.signal`` itself).
"""

from __future__ import annotations

import numpy as np


def lfilter(b, a, x: np.ndarray, zi: np.ndarray | None = None):
    """``scipy.signal.lfilter(b, a, x, axis=0, zi=zi)`` for a recursive filter of order 1 or 2 (the DMPs' springs),
    each column of ``x`` on its own.

    The direct form II transposed structure of scipy's C loop, one sample at a time: :math:`y_n = z_0 + b_0 x_n`,
    :math:`z_0 = (z_1 + x_n b_1) - y_n a_1`, :math:`z_1 = x_n b_2 - y_n a_2`, after ``b`` and ``a`` are divided by
    :math:`a_0` and padded with zeros to order 2 (which leaves an order-1 filter's bits as they are). On Python
    floats: 6 ms for 5200 samples of 6 DOFs, against 38 ms on numpy rows and scipy's 0.3 ms.

    Parameters
    ----------
    b, a : array, shape (3,) or shorter
        Numerator and denominator coefficients.
    x : array, shape (T, D)
        Input, filtered along axis 0.
    zi : array, shape (2, D), optional
        Initial delays; zero (initial rest) when not given.

    Returns
    -------
    y : array, shape (T, D)
    zf : array, shape (2, D)
        The final delays, only when ``zi`` is given.
    """
    b, a = np.atleast_1d(np.asarray(b, dtype=float)), np.atleast_1d(np.asarray(a, dtype=float))
    if not (2 <= len(a) <= 3 and len(b) <= 3):
        raise ValueError(f"expected a recursive filter of order 1 or 2 (len(a) 2 or 3, len(b) <= 3), got "
                         f"len(a) = {len(a)}, len(b) = {len(b)}")
    b0, b1, b2 = (np.concatenate([b, np.zeros(3 - len(b))]) / a[0]).tolist()
    _, a1, a2 = (np.concatenate([a, np.zeros(3 - len(a))]) / a[0]).tolist()
    x = np.asarray(x, dtype=float)
    z = np.zeros((2, x.shape[1])) if zi is None else np.asarray(zi, dtype=float).reshape(2, x.shape[1])
    columns, zf = [], np.empty((2, x.shape[1]))
    for d, column in enumerate(x.T.tolist()):
        z0, z1 = z[:, d].tolist()
        y = []
        for xn in column:
            yn = z0 + b0 * xn
            z0 = z1 + xn * b1 - yn * a1
            z1 = xn * b2 - yn * a2
            y.append(yn)
        columns.append(y)
        zf[:, d] = z0, z1
    y = np.array(columns, dtype=float).T.reshape(x.shape)
    return y if zi is None else (y, zf)


def first_order_hold(num, den, step_s: float) -> tuple[np.ndarray, np.ndarray]:
    """``scipy.signal.cont2discrete((num, den), step_s, method="foh")[:2]`` for a single-input, single-output,
    strictly proper transfer function: the discrete numerator (1, N+1) and denominator (N+1,).

    scipy's path, step by step: the coefficients divided by ``den[0]``; the controller canonical state space
    (``tf2ss``); the first-order hold by one matrix exponential (Franklin, Powell and Workman, pp. 204-206); back to
    a transfer function from the characteristic polynomials (``ss2tf``).
    """
    from scipy.linalg import expm  # 0.3 s to import, against scipy.signal's second; only a rollout needs it

    num, den = np.atleast_1d(np.asarray(num, dtype=float)), np.atleast_1d(np.asarray(den, dtype=float))
    if len(num) >= len(den) or den[0] == 0.0:
        raise ValueError(f"expected a strictly proper transfer function, got num {num} over den {den}")
    num, den = num / den[0], den / den[0]
    n = len(den) - 1
    num = np.concatenate([np.zeros(n + 1 - len(num)), num])[None, :]
    A = np.r_[-np.array([den[1:]]), np.eye(n - 1, n)]
    B = np.eye(n, 1)
    C = num[:, 1:] - np.outer(num[:, 0], den[1:])
    D = num[:, :1]
    em = np.zeros((n + 2, n + 2))
    em[:n, :n + 1] = np.block([A, B]) * step_s
    em[n, n + 1] = 1.0
    ms = expm(em)
    ms11, ms12, ms13 = ms[:n, :n], ms[:n, n:n + 1], ms[:n, n + 1:]
    ad, bd, dd = ms11, ms12 - ms13 + ms11 @ ms13, D + C @ ms13
    den_d = np.poly(ad)
    return (np.poly(ad - np.dot(bd, np.atleast_2d(C[0, :]))) + (dd[0] - 1) * den_d)[None, :], den_d
