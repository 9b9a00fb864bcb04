"""Hand-built neighbour lists for the behaviours' tests."""

import numpy as np


def csr(pos, radius):
    """Neighbour lists of ``pos`` (N, 2) within ``radius``: ``ptr``, ``idx`` (ascending,
    ``k`` included) and ``dist``."""
    pos = np.asarray(pos, dtype=np.float64)
    N = pos.shape[0]
    D = np.sqrt(((pos[:, None] - pos[None]) ** 2).sum(-1))
    ptr, idx, dist = [0], [], []
    for k in range(N):
        for l in range(N):
            if D[k, l] <= radius:
                idx.append(l)
                dist.append(D[k, l])
        ptr.append(len(idx))
    return (np.array(ptr, dtype=np.int64), np.array(idx, dtype=np.int64),
            np.array(dist, dtype=np.float64))
