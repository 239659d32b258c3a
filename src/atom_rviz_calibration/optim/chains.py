"""Transform chains ``world -> frame`` with calibrated factors in them.

A sensor's data frame (or a pattern's parent link) is reached from ``world_link`` through the
recorded transforms of each collection, some of which are being calibrated: a sensor's atomic
transform, an additional transform, a joint's origin / position bias. A :class:`Chain` keeps the
recorded parts between those *factors* multiplied out per collection, so

    ``T_world_end(c) = F0[c] @ X1(c) @ F1[c] @ X2(c) @ ... @ Fk[c]``

and gives, for the Jacobians, the map ``D`` (per collection, 6 x parameters) from the factors'
parameters to a right twist of ``T_world_end``: a right twist ``xi`` of factor ``Xi`` moves the end
frame by ``Ad((Fi @ ... @ Fk)^-1) xi``. Pure numpy.
"""
import numpy as np

from .frames import chain_product
from .joints import adjoint_inv


class Chain:
    """A chain of recorded transforms and calibrated factors over the collections.

    Parameters
    ----------
    segments : list of ndarray (C, 4, 4)
        The recorded parts, one more than ``factors``.
    factors : list of tuple
        ``("atomic", sensor)``, ``("tf", name)`` or ``("joint", name, q (C,))``.
    keys : list of str
        The ``parent-child`` keys of the whole chain (for messages).
    """

    def __init__(self, segments, factors, keys):
        self.segments, self.factors, self.keys = segments, factors, keys

    @classmethod
    def build(cls, keys, factor_of, collections, transforms, where):
        """Chain of ``keys`` (``parent-child``, world first) over ``collections`` (keys) whose
        ``transforms`` (list of dicts, one per collection) hold the recorded parts; ``factor_of(key)``
        gives the factor tuple of a calibrated transform, or None for a recorded one."""
        segs, factors, run = [], [], []

        def close():
            segs.append(np.array([chain_product(tfs, run, f"{where} (collection {c})")
                                  for c, tfs in zip(collections, transforms)]) if collections else np.zeros((0, 4, 4)))
        for key in keys:
            f = factor_of(key)
            if f is None:
                run.append(key)
                continue
            close()
            run = []
            factors.append(f)
        close()
        return cls(segs, factors, list(keys))

    @property
    def blocks(self):
        """The factors' ``(kind, name)``."""
        return [f[:2] for f in self.factors]

    def take(self, idx):
        """The chain over the collections ``idx`` (int array)."""
        return Chain([s[idx] for s in self.segments],
                     [f if f[0] != "joint" else (f[0], f[1], f[2][idx]) for f in self.factors], self.keys)

    def _factor(self, f, state, problem, n):
        if f[0] == "atomic":
            return np.broadcast_to(state.A[f[1]], (n, 4, 4))
        if f[0] == "tf":
            return np.broadcast_to(state.T[f[1]], (n, 4, 4))
        return problem.joints[f[1]].transform(state.J[f[1]], f[2])

    def evaluate(self, state, problem):
        """``T_world_end`` (C, 4, 4) at ``state``."""
        T = self.segments[0]
        for f, seg in zip(self.factors, self.segments[1:]):
            T = T @ self._factor(f, state, problem, len(seg)) @ seg
        return T

    def jacobian_map(self, state, problem):
        """``(D (C, 6, k), gcols (k,))``: global columns of the factors' parameters and the map of
        their increments to a right twist of the end frame, per collection."""
        lay = problem.layout
        n = len(self.segments[0])
        if not self.factors:
            return np.zeros((n, 6, 0)), np.zeros(0, int)
        suffix = self.segments[-1]
        Ds, cols = [], []
        for f, seg in zip(reversed(self.factors), reversed(self.segments[:-1])):
            Ad = adjoint_inv(suffix)
            if f[0] == "joint":
                Ds.append(Ad @ problem.joints[f[1]].twists(state.J[f[1]], f[2]))
                cols.append(lay.joints[f[1]])
            else:
                Ds.append(Ad)
                cols.append(lay.atomic[f[1]] if f[0] == "atomic" else lay.tfs[f[1]])
            suffix = seg @ self._factor(f, state, problem, n) @ suffix
        return np.concatenate(Ds[::-1], axis=2), np.concatenate(cols[::-1])
