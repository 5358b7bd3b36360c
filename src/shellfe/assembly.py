"""Global assembly of dense element blocks into a tangent, with the sparsity pattern computed once.

A tangent is a sum of dense blocks ``V_b`` (rows ``r_b``, columns ``c_b``): the element matrices of each
wall, and coupling blocks between two walls that are added together with their transpose (``mirror``).
:class:`BlockAssembler` turns them into

* a dense ``ndarray`` when ``n <= dense_limit`` (small problems: a cubic 4 x 16 periodic wall couples
  every control point with a quarter of the others, so a sparse format only adds indexing cost), summed
  by one ``np.bincount`` over the flat indices; or
* a CSR matrix whose structure (``indptr``, ``indices``) is computed once per *pattern* and reused
  while the caller's ``pattern_key`` is unchanged (a mesh's own elements: always; contact couplings:
  as long as the same element pairs touch). With the compiled kernels and the shell's node-major
  blocks the structure is node-level (node pairs, 9x fewer keys than entries) and every evaluation
  scatters the blocks into the data array through it (a binary search per node pair, no position
  per entry held in memory); otherwise the position of every block entry is cached and each
  evaluation is a single ``np.bincount`` of the values. Either way: no COO sort, no duplicate
  summation.
"""
from __future__ import annotations

from typing import Hashable, Sequence

import numpy as np
import scipy.sparse as sp

#: largest system assembled densely (a 1500 x 1500 float64 matrix is 18 MB; its Cholesky ~10 ms)
DENSE_LIMIT = 1500

Block = tuple[np.ndarray, np.ndarray, np.ndarray]       # rows (nb, da), cols (nb, db), values (nb, da, db)


def _flat(blocks: Sequence[Block], n: int) -> np.ndarray:
    return np.concatenate([(r[:, :, None].astype(np.int64) * n + c[:, None, :]).ravel() for r, c, _ in blocks]) \
        if blocks else np.zeros(0, np.int64)


def _values(blocks: Sequence[Block]) -> np.ndarray:
    return np.concatenate([v.ravel() for _, _, v in blocks]) if blocks else np.zeros(0)


class BlockAssembler:
    """Assemble ``sum_b V_b`` (+ ``V_b^T`` for mirrored blocks) into an ``n x n`` tangent."""

    def __init__(self, n: int, dense_limit: int = DENSE_LIMIT) -> None:
        if n < 1:
            raise ValueError(f"n must be >= 1 (got {n})")
        self.n = int(n)
        self.dense = self.n <= dense_limit
        self._key: Hashable | None = None
        self._cache: tuple | None = None
        self.pattern_builds = 0
        #: sparse, node-major, compiled: scatter the blocks through the node-level structure (no position
        #: array of every block entry, about a third of the assembly's memory); False: the cached positions
        self.scatter = True

    def assemble(self, blocks: Sequence[Block], mirrored: Sequence[Block] = (), pattern_key: Hashable | None = None):
        """Dense ndarray or CSR matrix of the blocks; ``pattern_key`` identifies their index layout
        (None: recompute it)."""
        n = self.n
        if pattern_key is None or pattern_key != self._key or self._cache is None:
            self._cache = self._pattern(blocks, mirrored)
            self._key = pattern_key
            self.pattern_builds += 1
        if self.dense:
            flat, flat_m = self._cache
            K = np.bincount(flat, _values(blocks), minlength=n * n).reshape(n, n)
            if mirrored:
                C = np.bincount(flat_m, _values(mirrored), minlength=n * n).reshape(n, n)
                K += C
                K += C.T
            return K
        if isinstance(self._cache[0], str):              # compiled scatter: no cached position per entry
            from . import compiled as cmp

            _, node_indptr, node_cols, indptr, indices = self._cache
            data = np.zeros(len(indices))
            for r, c, v in blocks:
                cmp.scatter_node_blocks(r, c, v, node_indptr, node_cols, data)
            for r, c, v in mirrored:
                cmp.scatter_node_blocks(r, c, v, node_indptr, node_cols, data)
                cmp.scatter_node_blocks(r, c, v, node_indptr, node_cols, data, transpose=True)
            return sp.csr_matrix((data, indices, indptr), shape=(n, n))
        pos, indptr, indices = self._cache
        vals = _values(list(blocks) + list(mirrored) + [(c, r, v.transpose(0, 2, 1)) for r, c, v in mirrored])
        data = np.bincount(pos, vals, minlength=len(indices))
        return sp.csr_matrix((data, indices, indptr), shape=(n, n))

    def stream(self, blocks: Sequence[Block], mirrored: Sequence[Block] = (),
               pattern_key: Hashable | None = None) -> "BlockSink | None":
        """A :class:`BlockSink` for the index layout of ``blocks`` and ``mirrored`` (their values may be None),
        or None where this assembler cannot stream (dense, not node-major, or no compiled scatter): then
        use :meth:`assemble`. Streaming holds only the CSR matrix, never all blocks at once."""
        if self.dense or not self.scatter or self.n % 3:
            return None
        from . import compiled as cmp

        allb = list(blocks) + list(mirrored) + [(c, r, v) for r, c, v in mirrored]
        if not cmp.enabled() or not all(_node_major(r) and _node_major(c) for r, c, _ in allb):
            return None
        if pattern_key is None or pattern_key != self._key or self._cache is None \
                or not isinstance(self._cache[0], str):
            self._cache = ("nodes",) + _node_structure(allb, self.n)
            self._key = pattern_key
            self.pattern_builds += 1
        return BlockSink(self.n, *self._cache[1:])

    def _pattern(self, blocks, mirrored):
        n = self.n
        if self.dense:
            return _flat(blocks, n), _flat(mirrored, n)
        allb = list(blocks) + list(mirrored) + [(c, r, v) for r, c, v in mirrored]
        if n % 3 == 0 and all(_node_major(r) and _node_major(c) for r, c, _ in allb):
            from . import compiled as cmp

            if cmp.enabled() and self.scatter:
                return ("nodes",) + _node_structure(allb, n)
            return _node_pattern(allb, n)
        flat = _flat(allb, n)
        uniq, pos = np.unique(flat, return_inverse=True)
        rows = uniq // n
        indptr = np.concatenate([[0], np.cumsum(np.bincount(rows, minlength=n))]).astype(np.int64)
        indices = (uniq % n).astype(np.int32 if n < 2 ** 31 else np.int64)
        return pos.astype(np.int64), indptr, indices


class BlockSink:
    """CSR data being filled block by block (:meth:`BlockAssembler.stream`); :meth:`matrix` when done.

    Every block must lie inside the structure the sink was made for (the compiled scatter's binary
    search finds each node pair in it)."""

    def __init__(self, n: int, node_indptr, node_cols, indptr, indices) -> None:
        self.n = n
        self._s = (node_indptr, node_cols)
        self._indptr, self._indices = indptr, indices
        self.data = np.zeros(len(indices))

    def add(self, r: np.ndarray, c: np.ndarray, V: np.ndarray) -> None:
        """Add blocks ``V`` (nb, da, db) at rows ``r`` (nb, da), columns ``c`` (nb, db)."""
        from . import compiled as cmp

        if len(r):
            cmp.scatter_node_blocks(r, c, V, *self._s, self.data)

    def add_mirrored(self, r: np.ndarray, c: np.ndarray, V: np.ndarray) -> None:
        """Add ``V`` at (r, c) and ``V^T`` at (c, r)."""
        from . import compiled as cmp

        if len(r):
            cmp.scatter_node_blocks(r, c, V, *self._s, self.data)
            cmp.scatter_node_blocks(r, c, V, *self._s, self.data, transpose=True)

    def matrix(self) -> sp.csr_matrix:
        return sp.csr_matrix((self.data, self._indices, self._indptr), shape=(self.n, self.n))


def _node_major(d: np.ndarray) -> bool:
    """Whether block dofs come in node triples ``3 node + (0, 1, 2)`` (the shell's dof layout)."""
    if d.shape[1] % 3:
        return False
    t = d.reshape(d.shape[0], -1, 3)
    return bool(np.all(t[:, :, 0] % 3 == 0) and np.all(t[:, :, 1] == t[:, :, 0] + 1)
                and np.all(t[:, :, 2] == t[:, :, 0] + 2))


def _node_structure(allb, n: int):
    """(node_indptr, node_cols, indptr, indices): the node-level pattern (sorted neighbour nodes of each node)
    and the CSR structure it implies (row 3a + k holds columns 3b + l for every neighbour b of a)."""
    nn = n // 3
    keys = np.unique(np.concatenate([((r[:, 0::3] // 3)[:, :, None].astype(np.int64) * nn
                                      + (c[:, 0::3] // 3)[:, None, :]).ravel() for r, c, _ in allb]))
    a_of = keys // nn
    node_cols = keys % nn
    node_indptr = np.concatenate([[0], np.cumsum(np.bincount(a_of, minlength=nn))]).astype(np.int64)
    rowlen = np.diff(node_indptr)
    k3 = np.arange(3)
    cols3 = (3 * node_cols[:, None] + k3).ravel()
    lens = np.repeat(3 * rowlen, 3)
    starts = np.repeat(3 * node_indptr[:-1], 3)
    indptr = np.concatenate([[0], np.cumsum(lens)]).astype(np.int64)
    idx = np.repeat(starts - indptr[:-1], lens) + np.arange(indptr[-1])
    indices = cols3[idx].astype(np.int32 if n < 2 ** 31 else np.int64)
    return node_indptr, node_cols.astype(np.int64), indptr, indices


def _node_pattern(allb, n: int):
    """CSR structure and block-entry positions from the node-level pattern (9x fewer keys to sort):
    row ``3a + k`` holds columns ``3b + l`` for the nodes b coupled to a, so the position of
    entry (3a+k, 3b+l) is ``9 indptr_a + 3 k len_a + 3 rank_a(b) + l``."""
    nn = n // 3
    keys = np.concatenate([((r[:, 0::3] // 3)[:, :, None].astype(np.int64) * nn + (c[:, 0::3] // 3)[:, None, :]).ravel()
                           for r, c, _ in allb])
    uniq, inv = np.unique(keys, return_inverse=True)
    a_of = uniq // nn
    node_indptr = np.concatenate([[0], np.cumsum(np.bincount(a_of, minlength=nn))]).astype(np.int64)
    rowlen = np.diff(node_indptr)
    rank = np.arange(len(uniq)) - node_indptr[a_of]
    base = 9 * node_indptr[a_of] + 3 * rank                  # position of (3a, 3b) before the k, l offsets
    k3 = np.arange(3)
    pos, off = [], 0
    for r, c, _ in allb:
        nb, nla, nlb = r.shape[0], r.shape[1] // 3, c.shape[1] // 3
        u = inv[off:off + nb * nla * nlb].reshape(nb, nla, nlb)
        off += nb * nla * nlb
        p = (base[u][:, :, None, :, None] + (3 * rowlen[a_of[u]])[:, :, None, :, None] * k3[None, None, :, None, None]
             + k3[None, None, None, None, :])                # (nb, nla, k, nlb, l)
        pos.append(p.reshape(-1))
    cols3 = (3 * (uniq % nn)[:, None] + k3).ravel()
    lens = np.repeat(3 * rowlen, 3)
    starts = np.repeat(3 * node_indptr[:-1], 3)
    indptr = np.concatenate([[0], np.cumsum(lens)]).astype(np.int64)
    idx = np.repeat(starts - indptr[:-1], lens) + np.arange(indptr[-1])
    indices = cols3[idx].astype(np.int32 if n < 2 ** 31 else np.int64)
    return np.concatenate(pos), indptr, indices
