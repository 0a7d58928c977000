"""The paper's dissimilarity D_alpha between a motor representation h and the sensor positions p."""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import PartitionSpec
from scipy.spatial import procrustes

from mjx_space.devices import local_mesh

BLOCK = 256
WHOLE_MAX = 4096  # up to this many points, one block: a scan of smaller blocks is slower on CPU


def project_positions(h: jax.Array, p: jax.Array) -> jax.Array:
    """Positions mapped into h-space by the linear regression of h on p (with intercept): A p + b."""
    x = jnp.concatenate([p, jnp.ones_like(p[:, :1])], 1)
    coef, *_ = jnp.linalg.lstsq(x, h)
    return x @ coef


def explained(h: jax.Array, p: jax.Array) -> jax.Array:
    """The share of h's variance that a linear function of p explains (R^2 of the regression of h on p)."""
    q = project_positions(h, p)
    return 1.0 - jnp.sum((h - q) ** 2) / jnp.sum((h - h.mean(0)) ** 2)


def _blocks(x: jax.Array, block: int):
    n = x.shape[0]
    pad = (-n) % block
    xp = jnp.concatenate([x, jnp.zeros((pad, x.shape[1]), x.dtype)])
    valid = jnp.arange(n + pad) < n
    return xp.reshape(-1, block, x.shape[1]), valid.reshape(-1, block)


def _sq_dist(a: jax.Array, b: jax.Array) -> jax.Array:
    return sum((a[:, None, k] - b[None, :, k]) ** 2 for k in range(a.shape[1]))


def _pairwise_fold(h: jax.Array, q: jax.Array, fn, init, block: int):
    """Fold fn(acc, dh2, dq2, mask) over the pairs i < j in blocks: squared distances, bounded memory.

    Only block pairs (I, J) with I <= J are visited (half the work); mask keeps i < j and real points.
    """
    hb, valid = _blocks(h, block)
    qb, _ = _blocks(q, block)
    nb = hb.shape[0]
    bi, bj = np.triu_indices(nb)
    local = np.arange(block)
    upper = local[:, None] < local[None, :]

    def step(acc, ij):
        i, j = ij
        mask = valid[i][:, None] & valid[j][None, :] & ((i < j) | upper)
        return fn(acc, _sq_dist(hb[i], hb[j]), _sq_dist(qb[i], qb[j]), mask), None

    return jax.lax.scan(step, init, (jnp.asarray(bi), jnp.asarray(bj)))[0]


def _check(h, p) -> None:
    if h.ndim != 2 or p.ndim != 2 or h.shape[0] != p.shape[0] or h.shape[0] < 2:
        raise ValueError(f"h, p: expected h (N, k) and p (N, d) with the same N >= 2, got {h.shape} and {p.shape}")


def dissimilarity(h: jax.Array, p: jax.Array, alpha=0.0, block: int = BLOCK) -> jax.Array:
    """The paper's D_alpha: mean over pairs i < j of |d_h - d_p| exp(-alpha d_p).

    p is first mapped into h-space by linear regression; each set of pairwise distances is divided
    by its own maximum. alpha may be a scalar or a 1-D array (a profile). Memory O(N^2) up to
    WHOLE_MAX points, O(block^2) above (N = 20,000 runs in blocks).
    """
    h, p = jnp.asarray(h, jnp.float32), jnp.asarray(p, jnp.float32)
    _check(h, p)
    return _dissimilarity(h, p, jnp.asarray(alpha, jnp.float32), block, reference=False)


def dissimilarity_reference_variant(h: jax.Array, p: jax.Array, alpha=0.0, block: int = BLOCK) -> jax.Array:
    """The reference code's variant (not the paper's formula): mean over pairs of |dh - dq| / max(dh) exp(-alpha dq /
    max(dq)).

    dh and dq are the raw distances of h and of the projected positions: the difference is divided
    by the h distances' maximum only, the weight's distance by its own maximum (docs/reference.md).
    """
    h, p = jnp.asarray(h, jnp.float32), jnp.asarray(p, jnp.float32)
    _check(h, p)
    return _dissimilarity(h, p, jnp.asarray(alpha, jnp.float32), block, reference=True)


def dissimilarity_split(h: jax.Array, p: jax.Array, alpha=0.0) -> jax.Array:
    """`dissimilarity` with its block pairs shared out over this process's devices: the same D, faster on several cores.

    For concrete arrays of up to WHOLE_MAX points and a scalar or 1-D alpha, called from the host
    (not inside jit); the sweep's own metric runs inside each run's program on one device.
    """
    h, p = jnp.asarray(h, jnp.float32), jnp.asarray(p, jnp.float32)
    _check(h, p)
    alpha = jnp.asarray(alpha, jnp.float32)
    if h.shape[0] > WHOLE_MAX or alpha.ndim > 1:
        raise ValueError(
            f"dissimilarity_split: up to {WHOLE_MAX} points and a scalar or 1-D alpha, got {h.shape[0]} "
            f"points and alpha of shape {alpha.shape}; use dissimilarity"
        )
    return _split_pairs(h, p, alpha, False, jax.local_device_count())


ROW_BLOCK = 384  # the devices' path: blocks of about this many points, so that I <= J wastes little


@functools.cache
def _pairs_program(reference: bool, n_alphas: int):
    """The pair sums over block pairs (I, J), I <= J, shared out over the local devices.

    Each device takes its share of the block pairs at once (one fused loop per pass): the maxima
    of the squared distances, pmax, then the terms recomputed and summed, psum.
    """

    def local(bi, bj, real, hb, qb, vb, alphas):
        b = hb.shape[1]
        upper = jnp.arange(b)[:, None] < jnp.arange(b)[None, :]
        mask = real[:, None, None] & vb[bi][:, :, None] & vb[bj][:, None, :] & ((bi < bj)[:, None, None] | upper[None])
        sq = jax.vmap(_sq_dist)
        m2 = jnp.stack(
            [jnp.max(jnp.where(mask, sq(hb[bi], hb[bj]), 0.0)), jnp.max(jnp.where(mask, sq(qb[bi], qb[bj]), 0.0))]
        )
        inv_h, inv_q = jax.lax.rsqrt(jnp.maximum(jax.lax.pmax(m2, "d"), 1e-30))
        # Recompute the distances in the second pass (fused into its sum) instead of storing them.
        hb, qb = jax.lax.optimization_barrier((hb, qb))
        dh, dq = jnp.sqrt(sq(hb[bi], hb[bj])), jnp.sqrt(sq(qb[bi], qb[bj]))
        if n_alphas == 1:
            s = jnp.sum(jnp.where(mask[None], _terms(dh, dq, inv_h, inv_q, alphas, reference), 0.0), axis=(1, 2, 3))
        else:
            s = jax.lax.map(
                lambda a: jnp.sum(jnp.where(mask, _terms(dh, dq, inv_h, inv_q, a, reference)[0], 0.0)), alphas
            )
        return jax.lax.psum(s, "d")

    pair, whole = PartitionSpec("d"), PartitionSpec()
    return jax.jit(
        jax.shard_map(
            local,
            mesh=local_mesh(),
            in_specs=(pair, pair, pair, whole, whole, whole, whole),
            out_specs=whole,
            check_vma=False,
        )
    )


@functools.cache
def _block_pairs(n: int, n_dev: int) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """Block size, and the block pairs I <= J padded to a multiple of n_dev (which of them are real)."""
    k = -(-n // ROW_BLOCK)
    bi, bj = np.triu_indices(k)
    pad = (-bi.size) % n_dev
    real = np.arange(bi.size + pad) < bi.size
    return -(-n // k), np.pad(bi, (0, pad)), np.pad(bj, (0, pad)), real


@functools.partial(jax.jit, static_argnames=("block",))
def _pairs_inputs(h, p, alpha, block: int):
    """The points of h and q in blocks (padded), which of them are real, and the alphas."""
    hb, vb = _blocks(h, block)
    qb, _ = _blocks(project_positions(h, p), block)
    return hb, qb, vb, jnp.atleast_1d(alpha)


def _split_pairs(h, p, alpha, reference: bool, n_dev: int) -> jax.Array:
    n = h.shape[0]
    block, bi, bj, real = _block_pairs(n, n_dev)
    hb, qb, vb, alphas = _pairs_inputs(h, p, alpha, block)
    s = _pairs_program(reference, alphas.shape[0])(bi, bj, real, hb, qb, vb, alphas)
    return (s / (n * (n - 1) / 2)).reshape(alpha.shape)


def _terms(dh, dq, inv_h, inv_q, alphas, reference: bool):
    """|d_h - d_p| exp(-alpha d_p) per alpha (leading axis) for raw pair distances dh, dq."""
    if reference:
        diff, weight_d = jnp.abs(dh - dq) * inv_h, dq * inv_q
    else:
        diff, weight_d = jnp.abs(dh * inv_h - dq * inv_q), dq * inv_q
    return diff[None] * jnp.exp(-alphas.reshape((-1,) + (1,) * dh.ndim) * weight_d[None])


@functools.partial(jax.jit, static_argnames=("block", "reference"))
def _dissimilarity(h, p, alpha, block, reference):
    q = project_positions(h, p)
    n = h.shape[0]
    alphas = jnp.atleast_1d(alpha)
    if n <= WHOLE_MAX and alphas.shape[0] > 1:
        # A profile: the pair distances once, then one fused reduction per alpha (3x faster than
        # the blocks below for 21 alphas); the diagonal adds nothing, so i < j is half the total.
        dh2, dq2 = _sq_dist(h, h), _sq_dist(q, q)
        inv_h, inv_q = jax.lax.rsqrt(jnp.maximum(jnp.stack([dh2.max(), dq2.max()]), 1e-30))
        dh, dq = jnp.sqrt(dh2), jnp.sqrt(dq2)
        s = jax.lax.map(lambda a: jnp.sum(_terms(dh, dq, inv_h, inv_q, a, reference)), alphas) / 2
    else:
        # One alpha: a single fused pass per block (the whole matrix as one block up to WHOLE_MAX).
        block = n if n <= WHOLE_MAX else min(block, n)

        def maxima(acc, dh2, dq2, mask):
            return jnp.maximum(acc, jnp.stack([jnp.max(jnp.where(mask, dh2, 0)), jnp.max(jnp.where(mask, dq2, 0))]))

        m2 = _pairwise_fold(h, q, maxima, jnp.zeros(2), block)
        inv_h, inv_q = jax.lax.rsqrt(jnp.maximum(m2, 1e-30))

        def total(acc, dh2, dq2, mask):
            terms = _terms(jnp.sqrt(dh2), jnp.sqrt(dq2), inv_h, inv_q, alphas, reference)
            return acc + jnp.sum(jnp.where(mask[None], terms, 0.0), axis=(1, 2))

        s = _pairwise_fold(h, q, total, jnp.zeros(alphas.shape), block)
    return (s / (n * (n - 1) / 2)).reshape(jnp.shape(alpha))


def singular_values(x: jax.Array) -> jax.Array:
    """Singular values of x after removing its column means (x: (N, k) embedding or weights)."""
    x = jnp.asarray(x, jnp.float32)
    return jnp.linalg.svd(x - x.mean(0), compute_uv=False)


def between(h_a: np.ndarray, h_b: np.ndarray) -> dict[str, float]:
    """How far two runs' h on one grid are apart: D0 and D10 of each against the other (the other's points mapped by the
    affine fit), both ways averaged, and the Procrustes disparity (scipy; h of one dimension)."""
    alphas = np.array([0.0, 10.0])
    ab = np.asarray(dissimilarity(h_a, h_b, alphas), np.float64)
    ba = np.asarray(dissimilarity(h_b, h_a, alphas), np.float64)
    out = {"hdist_D0": float((ab[0] + ba[0]) / 2), "hdist_D10": float((ab[1] + ba[1]) / 2)}
    if h_a.shape == h_b.shape:
        out["procrustes"] = float(procrustes(h_a, h_b)[2])
    return out
