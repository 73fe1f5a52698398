"""Direct kinematics of the platform kinds: every assembly mode X of given joints q.

Once the joints are given, leg i only says that C_i(X) lies at distance d_i(q_i) from the point
B_i(q_i), so each platform kind has one problem, whatever its legs:

- point platform: P on two circles (centres B_i, radii d_i): both intersections, the one with
  det A > 0 first;
- translation platform: P on three spheres (centres B_i - attach_i, radii d_i): the
  circumcentre of the centres and the normal of their plane, then Newton polish, the lower
  solution first;
- spatial platform (six legs): no closed form (up to 40 complex solutions for a general 6-6
  platform); a numerical search: damped Newton on F from a fixed set of seeds (both sides of
  the base, yaws every 60 degrees, tilts of 0 and 30 degrees), every root polished to
  |F| <= 1e-12 |d|^2 and de-duplicated. The roots it returns are *found*, never claimed to be
  all of them;
- planar platform: for fixed phi, F_2 - F_1 and F_3 - F_1 are linear in p; substituting their
  solution into F_1 leaves a trigonometric polynomial of degree 3 in phi, i.e. a degree-6
  polynomial in z = exp(i phi) whose roots on the unit circle are the assembly modes. Its seven
  Fourier coefficients come from 16 samples (an FFT), or, when no B_i moves (length legs: the
  3-RPR), from a matrix product with the monomials of (d_1^2, d_2^2, d_3^2), of which they are
  a quadratic polynomial. The real roots are isolated and polished on the circle itself
  (:mod:`moveplan.robots._trig_roots`); the rare rows whose roots nearly merge fall back to the
  companion matrix of the degree-6 polynomial. Every solution is polished by Newton on F and
  kept only where its residual vanishes.
"""

from __future__ import annotations

import numpy as np

from moveplan.robots._trig_roots import real_roots

__all__ = ["circles", "planar", "spatial", "spheres"]

_SAMPLES = 16  # angles at which the trigonometric polynomial is sampled (>= 7 needed)
_NEWTON_STEPS = 16
_RESIDUAL_TOL = 1e-10  # accepted |F_i|, relative to the squared length scale of the row
_UNIT_CIRCLE_TOL = 1e-3  # candidate roots: | |z| - 1 | below this (polishing decides)
_DUPLICATE_TOL = 1e-7  # two solutions closer than this (relative) are one
_SINGULAR_SYSTEM = 1e-2  # |D| / (|u2| |u3|) below this: p from a line and a circle
_ROOT_SAMPLES = 32  # first grid of the root isolation on [-pi, pi)
_ROOT_SUBDIVISIONS = 8  # four-way splits of an undecided interval before the companion matrix
_CHUNK = 1 << 13  # joint vectors per batch: temporary arrays that stay in cache
_SPHERE_NEWTON_STEPS = 3
_SPHERE_RESIDUAL_TOL = 1e-9  # accepted |F_i| / d^2 of a three-spheres solution


def _legs(robot, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The legs' points B_i(q_i), (N, n, dim), and lengths d_i(q_i), (N, n)."""
    points = np.stack([leg.point(q[:, i]) for i, leg in enumerate(robot.legs)], axis=1)
    lengths = np.stack([leg.length(q[:, i]) for i, leg in enumerate(robot.legs)], axis=1)
    return points, lengths


def _cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


# ------------------------------------------------------------------------------ two circles
def circles(robot, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Both assembly modes of a point platform: X (N, 2, 2), det A > 0 first, and the
    validity mask (N, 2)."""
    q = np.asarray(q, dtype=float)
    centres, radii = _legs(robot, q)
    b1, b2 = centres[:, 0], centres[:, 1]
    d1, d2 = radii[:, 0], radii[:, 1]
    span = b2 - b1
    dist = np.hypot(span[:, 0], span[:, 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        along = (d1**2 - d2**2 + dist**2) / (2 * dist)
        h2 = d1**2 - along**2
        valid = (dist > 0) & (h2 > 0)
        h = np.sqrt(np.where(valid, h2, np.nan))
        unit = span / dist[:, None]
    normal = np.stack([-unit[:, 1], unit[:, 0]], axis=1)
    middle = b1 + along[:, None] * unit
    # P = M + h n lies left of B1 -> B2: (P - B1) x (P - B2) > 0, so det A > 0 first
    X = np.stack([middle + h[:, None] * normal, middle - h[:, None] * normal], axis=1)
    valid2 = np.repeat(valid[:, None], 2, axis=1)
    X[~valid2] = np.nan
    return X, valid2


# ----------------------------------------------------------------------------- three spheres
def spheres(robot, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Both assembly modes of a translation platform: X (N, 2, 3), the lower platform
    (smaller z) first, and the validity mask (N, 2); a degenerate triangle of centres
    (collinear: a circle of solutions, or none) is invalid."""
    q = np.asarray(q, dtype=float)
    points, radii = _legs(robot, q)
    H = points - np.asarray(robot.attach, dtype=float)[None]
    rod = radii[:, 0]
    a = H[:, 1] - H[:, 0]
    b = H[:, 2] - H[:, 0]
    n = np.cross(a, b)
    n2 = np.einsum("ni,ni->n", n, n)
    scale = np.einsum("ni,ni->n", a, a) * np.einsum("ni,ni->n", b, b)
    regular = n2 > 1e-12 * scale
    with np.errstate(divide="ignore", invalid="ignore"):
        safe = np.where(regular, n2, 1.0)
        # the circumcentre of H_1 H_2 H_3 (equal radii) or, for unequal radii, the point of
        # the plane equidistant in the power sense: |O - H_i|^2 - d_i^2 equal for all i
        alpha = 0.5 * (np.einsum("ni,ni->n", a, a) - radii[:, 1] ** 2 + rod**2)
        beta = 0.5 * (np.einsum("ni,ni->n", b, b) - radii[:, 2] ** 2 + rod**2)
        offset = (alpha[:, None] * np.cross(b, n) + beta[:, None] * np.cross(n, a)) / \
            safe[:, None]
        h2 = rod**2 - np.einsum("ni,ni->n", offset, offset)
        valid = regular & (h2 >= 0)
        h = np.sqrt(np.where(valid, h2, np.nan))
        unit = n / np.sqrt(safe)[:, None]
    center = H[:, 0] + offset
    X = np.stack([center - h[:, None] * unit, center + h[:, None] * unit], axis=1)
    X = _sphere_polish(robot, X, q)
    residual = np.abs(robot.constraint(X.reshape(-1, 3), np.repeat(q, 2, axis=0)))
    size = np.repeat(np.max(radii, axis=1) ** 2, 2)
    ok = (np.max(residual, axis=1) <= _SPHERE_RESIDUAL_TOL * size).reshape(-1, 2)
    valid2 = np.repeat(valid[:, None], 2, axis=1) & ok
    swap = valid2.all(axis=1) & (X[:, 0, 2] > X[:, 1, 2])
    X[swap] = X[swap][:, ::-1]
    X[~valid2] = np.nan
    return X, valid2


def _sphere_polish(robot, X: np.ndarray, q: np.ndarray) -> np.ndarray:
    flat = X.reshape(-1, 3).copy()
    joints = np.repeat(q, 2, axis=0)
    finite = np.isfinite(flat).all(axis=1)
    for _ in range(_SPHERE_NEWTON_STEPS):
        if not finite.any():
            break
        A, _ = robot.jacobians(flat[finite], joints[finite])
        F = robot.constraint(flat[finite], joints[finite])
        det = np.linalg.det(A)
        good = np.abs(det) > 1e-12 * np.prod(np.linalg.norm(A, axis=2), axis=1)
        step = np.zeros_like(F)
        if good.any():
            step[good] = np.linalg.solve(A[good], F[good][..., None])[..., 0]
        rows = np.flatnonzero(finite)
        flat[rows] -= step
    return flat.reshape(X.shape)


# --------------------------------------------------------------------- the planar polynomial
def _rotate(phi: np.ndarray, points: np.ndarray) -> np.ndarray:
    """R(phi) applied to ``points`` (k, 2): result (phi.shape + (k, 2))."""
    c, s = np.cos(phi)[..., None], np.sin(phi)[..., None]
    return np.stack(
        [c * points[:, 0] - s * points[:, 1], s * points[:, 0] + c * points[:, 1]], axis=-1
    )


def _cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for (N, 3) rows (np.cross's axis handling costs more than the arithmetic)."""
    return np.column_stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
                            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]])


def _solve3(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """matrix^-1 rhs for (N, 3, 3) and (N, 3), by cofactors; 0 where matrix is singular."""
    r0, r1, r2 = matrix[:, 0], matrix[:, 1], matrix[:, 2]
    cofactors = (_cross3(r1, r2), _cross3(r2, r0), _cross3(r0, r1))
    det = np.einsum("ni,ni->n", r0, cofactors[0])
    numer = sum(rhs[:, i, None] * cofactors[i] for i in range(3))
    size = np.prod(np.linalg.norm(matrix, axis=2), axis=1)
    regular = np.abs(det) > 1e-14 * size
    return np.where(regular[:, None], numer / np.where(regular, det, 1.0)[:, None], 0.0)


def _monomials(squares: np.ndarray) -> np.ndarray:
    """(N, 10): 1, r_i, r_i^2, r_i r_j of r = (d1^2, d2^2, d3^2), for squares (N, 3)."""
    r1, r2, r3 = squares.T
    return np.column_stack([np.ones_like(r1), r1, r2, r3, r1 * r1, r2 * r2, r3 * r3,
                            r1 * r2, r1 * r3, r2 * r3])


def _real_fourier(fourier: np.ndarray) -> np.ndarray:
    """(N, 7) real coefficients (a0, a1, b1, a2, b2, a3, b3) from the complex FFT ones."""
    out = np.empty((len(fourier), 7))
    out[:, 0] = fourier[:, 0].real
    out[:, 1::2] = 2.0 * fourier[:, 1:4].real
    out[:, 2::2] = -2.0 * fourier[:, 1:4].imag
    return out


class PlanarDirect:
    """The direct kinematics of one planar-platform robot (its attach points and legs)."""

    def __init__(self, robot) -> None:
        self.robot = robot
        self.attach = np.asarray(robot.attach, dtype=float)
        #: no leg's B_i moves: the polynomial's coefficients are quadratic in the d_i^2
        self.fixed = all(leg.fixed_point for leg in robot.legs)
        self._basis = None

    def __call__(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Every real assembly mode of joints q (N, 3): X (N, 6, 3), phi in [-pi, pi), each
        row sorted by phi, invalid entries (NaN) last; the mask (N, 6)."""
        q = np.asarray(q, dtype=float)
        modes = self.robot.max_assembly_modes
        X = np.full((len(q), modes, 3), np.nan)
        valid = np.zeros((len(q), modes), dtype=bool)
        for start in range(0, len(q), _CHUNK):
            batch = slice(start, start + _CHUNK)
            X[batch], valid[batch] = self._batch(q[batch])
        return X, valid

    # --------------------------------------------------------------------------- the algebra
    def _eliminated(self, phi: np.ndarray, bases: np.ndarray, lengths: np.ndarray):
        """The linear system w . u_i = g_i (i = 2, 3, from F_i - F_1) in w = C1 - B1, for angles
        phi (N, M), leg points ``bases`` (N, 3, 2) and lengths (N, 3): u (N, M, 2, 2), g (N, M,
        2), D = det, N_w = D w and Phi = |N_w|^2 - d1^2 D^2, all (N, M) but N_w (N, M, 2)."""
        b = self.attach
        offsets_b = b[1:] - b[0]  # (2, 2)
        offsets_a = bases[:, 1:] - bases[:, :1]  # (N, 2, 2)
        rotated = _rotate(phi, offsets_b)  # (N, M, 2, 2)
        u = rotated - offsets_a[:, None]
        k = (lengths[:, 1:] ** 2 - lengths[:, :1] ** 2 - np.sum(offsets_b**2, axis=1)
             - np.sum(offsets_a**2, axis=2))
        g = 0.5 * k[:, None, :] + np.einsum("nmij,nij->nmi", rotated, offsets_a)
        u2, u3, g2, g3 = u[..., 0, :], u[..., 1, :], g[..., 0], g[..., 1]
        det = _cross2(u2, u3)
        numer = np.stack(
            [u3[..., 1] * g2 - u2[..., 1] * g3, u2[..., 0] * g3 - u3[..., 0] * g2], axis=-1
        )
        return u, g, det, numer, np.sum(numer**2, axis=-1) - lengths[:, :1] ** 2 * det**2

    def _positions(self, phi: np.ndarray, bases: np.ndarray, lengths: np.ndarray) -> np.ndarray:
        """Starting guesses for w = C1 - B1 at root angles phi (N, M): (N, 2 M, 2).

        Where the linear system is well conditioned, w = N_w / D (second half NaN). Near D = 0
        w is ill-determined by it: both intersections of the circle |w| = d1 with the better
        line w . u_i = g_i, for Newton to sort out."""
        b = self.attach
        (d2x, d2y), (d3x, d3y) = b[1:] - b[0]
        offsets_a = bases[:, 1:] - bases[:, :1]
        e2x, e2y = offsets_a[:, 0, 0, None], offsets_a[:, 0, 1, None]
        e3x, e3y = offsets_a[:, 1, 0, None], offsets_a[:, 1, 1, None]
        c, s = np.cos(phi), np.sin(phi)
        r2x, r2y = c * d2x - s * d2y, s * d2x + c * d2y  # R(phi) (b_i - b_1)
        r3x, r3y = c * d3x - s * d3y, s * d3x + c * d3y
        u2x, u2y, u3x, u3y = r2x - e2x, r2y - e2y, r3x - e3x, r3y - e3y
        k = (lengths[:, 1:] ** 2 - lengths[:, :1] ** 2 - np.sum((b[1:] - b[0]) ** 2, axis=1)
             - np.sum(offsets_a**2, axis=2))
        g2 = 0.5 * k[:, :1] + (r2x * e2x + r2y * e2y)
        g3 = 0.5 * k[:, 1:] + (r3x * e3x + r3y * e3y)
        det = u2x * u3y - u2y * u3x
        length2, length3 = np.sqrt(u2x * u2x + u2y * u2y), np.sqrt(u3x * u3x + u3y * u3y)
        near = ~(np.abs(det) >= _SINGULAR_SYSTEM * length2 * length3)
        third = length3 > length2  # the longer u_i gives the better line (u2 on a tie)
        length = np.where(third, length3, length2)
        with np.errstate(divide="ignore", invalid="ignore"):
            unit_x = np.where(third, u3x, u2x) / length
            unit_y = np.where(third, u3y, u2y) / length
            foot = np.where(third, g3, g2) / length
            solved_x = (u3y * g2 - u2y * g3) / det
            solved_y = (u2x * g3 - u3x * g2) / det
        half = np.sqrt(np.maximum(lengths[:, :1] ** 2 - foot**2, 0.0))
        first = np.stack([np.where(near, foot * unit_x - half * unit_y, solved_x),
                          np.where(near, foot * unit_y + half * unit_x, solved_y)], axis=-1)
        second = np.stack([np.where(near, foot * unit_x + half * unit_y, np.nan),
                           np.where(near, foot * unit_y - half * unit_x, np.nan)], axis=-1)
        return np.concatenate([first, second], axis=1)

    def _to_pose(self, phi: np.ndarray, w: np.ndarray, first_base: np.ndarray) -> np.ndarray:
        """Pose (..., 3) from phi and w = C1 - B1: p = B1 + w - R(phi) b1 (``first_base``:
        B1 per row, broadcast against phi)."""
        p = first_base + w - _rotate(phi, self.attach[:1])[..., 0, :]
        return np.concatenate([p, phi[..., None]], axis=-1)

    def _phi_basis(self, bases: np.ndarray) -> np.ndarray:
        """(10, 7): the real Fourier coefficients of Phi of each monomial of
        :func:`_monomials`, for fixed leg points; computed once, by interpolation at 10 leg
        vectors."""
        if self._basis is None:
            unit = np.eye(3)
            nodes = np.vstack([np.zeros(3), unit, 2.0 * unit, unit[[0, 0, 1]] + unit[[1, 2, 2]]])
            nodes *= float(self.robot.joint_bounds[:, 1].max()) ** 2  # squared legs' size
            samples = 2.0 * np.pi * np.arange(_SAMPLES) / _SAMPLES
            fixed = np.broadcast_to(bases[:1], (10, 3, 2))
            values = self._eliminated(np.broadcast_to(samples, (10, _SAMPLES)), fixed,
                                      np.sqrt(nodes))
            fourier = np.fft.fft(values[-1], axis=1) / _SAMPLES
            self._basis = np.linalg.solve(_monomials(nodes), _real_fourier(fourier))
        return self._basis

    def _coefficients(self, bases: np.ndarray, lengths: np.ndarray) -> np.ndarray:
        """(N, 7) real Fourier coefficients of Phi per row."""
        if self.fixed:
            return np.einsum("nm,mc->nc", _monomials(lengths**2), self._phi_basis(bases))
        samples = 2.0 * np.pi * np.arange(_SAMPLES) / _SAMPLES
        values = self._eliminated(np.broadcast_to(samples, (len(bases), _SAMPLES)), bases,
                                  lengths)[-1]
        return _real_fourier(np.fft.fft(values, axis=1) / _SAMPLES)

    def _batch(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One batch of joints (N, 3): roots of Phi on the circle, then a pose per root (two
        where the linear system is near singular), Newton on F, duplicates removed; rows whose
        roots could not be isolated go to the companion matrix."""
        n, modes = len(q), self.robot.max_assembly_modes
        finite = np.flatnonzero(np.all(np.isfinite(q), axis=1))  # NaN joints: no mode
        bases, lengths = _legs(self.robot, q[finite])
        coefficients = self._coefficients(bases, lengths)
        roots, phi, unresolved = real_roots(coefficients, _ROOT_SAMPLES, _ROOT_SUBDIVISIONS)
        rows = finite[roots]
        local = roots
        positions = self._positions(phi[:, None], bases[local], lengths[local])
        second = np.isfinite(positions[:, 1, 0])
        rows = np.concatenate([rows, rows[second]])
        local = np.concatenate([local, local[second]])
        phi = np.concatenate([phi, phi[second]])
        poses = self._to_pose(phi, np.concatenate([positions[:, 0], positions[second, 1]]),
                              bases[local, 0])
        poses, found = self._polish(poses[:, None], q[rows])
        rows, poses = self._unique(rows[found[:, 0]], poses[found[:, 0], 0])
        # the k-th solution of its row (rows and phi ascending) goes to slot k
        starts = np.searchsorted(rows, rows)
        slot = np.arange(rows.size) - starts
        kept = slot < modes
        X = np.full((n, modes, 3), np.nan)
        X[rows[kept], slot[kept]] = poses[kept]
        valid = np.zeros((n, modes), dtype=bool)
        valid[rows[kept], slot[kept]] = True
        hard = finite[unresolved]
        if hard.size:
            X[hard], valid[hard] = self._companion(q[hard])
        return X, valid

    def _unique(self, rows: np.ndarray, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Solutions (rows (R,), poses (R, 3)) sorted by row then phi, without repeats: a pose
        closer than _DUPLICATE_TOL (relative) to one of the three before it in its row, or to
        its row's first pose across phi = pi, is dropped."""
        order = np.lexsort((poses[:, 2], rows))
        rows, poses = rows[order], poses[order]
        phi = poses[:, 2]
        pairs = []  # (earlier, later) pairs close in phi: the only ones that can repeat
        for lag in (1, 2, 3):
            later = np.flatnonzero((rows[lag:] == rows[:-lag])
                                   & (phi[lag:] - phi[:-lag] < _DUPLICATE_TOL)) + lag
            pairs.append((later - lag, later))
        last = np.flatnonzero(np.r_[rows[1:] != rows[:-1], True]) if rows.size else rows
        first = np.searchsorted(rows, rows[last])
        wrapped = (last > first + 3) & (phi[first] + 2.0 * np.pi - phi[last] < _DUPLICATE_TOL)
        pairs.append((first[wrapped], last[wrapped]))
        earlier, later = (np.concatenate(x) for x in zip(*pairs))
        delta = poses[later] - poses[earlier]
        delta[:, 2] = np.angle(np.exp(1j * delta[:, 2]))  # phi modulo 2 pi
        scale = np.array([self.robot.length_scale, self.robot.length_scale, 1.0])
        repeat = np.zeros(rows.size, dtype=bool)
        repeat[later[np.max(np.abs(delta) / scale, axis=1) < _DUPLICATE_TOL]] = True
        return rows[~repeat], poses[~repeat]

    def _companion(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """By the eigenvalues of the companion matrix of the degree-6 polynomial: slower, kept
        for the rows whose roots nearly merge."""
        n, modes = len(q), self.robot.max_assembly_modes
        bases, lengths = _legs(self.robot, q)
        samples = 2.0 * np.pi * np.arange(_SAMPLES) / _SAMPLES
        values = self._eliminated(np.broadcast_to(samples, (n, _SAMPLES)), bases, lengths)[-1]
        # Phi is a real trigonometric polynomial of degree 3: exact Fourier coefficients.
        fourier = np.fft.fft(np.nan_to_num(values), axis=1) / _SAMPLES
        # z^3 Phi(z) = sum_j alpha_(j-3) z^j, highest power first; alpha_(-k) = conj(alpha_k).
        coeffs = np.concatenate([fourier[:, 3::-1], np.conj(fourier[:, 1:4])], axis=1)
        scale = np.max(np.abs(coeffs), axis=1, keepdims=True)
        scale[~(scale > 0)] = 1.0  # Phi = 0 throughout: NaN legs, or a continuum of solutions
        coeffs = coeffs / scale
        # a vanishing leading coefficient (special designs) pushes spurious roots to infinity
        lead = np.where(np.abs(coeffs[:, :1]) < 1e-13, 1e-13, coeffs[:, :1])
        companion = np.zeros((n, modes, modes), dtype=complex)
        companion[:, 0, :] = -coeffs[:, 1:] / lead
        companion[:, np.arange(1, modes), np.arange(modes - 1)] = 1.0
        roots = np.linalg.eigvals(companion)
        candidate = np.abs(np.abs(roots) - 1.0) < _UNIT_CIRCLE_TOL
        phi = np.angle(roots)
        phi[~candidate] = np.nan
        phi = np.concatenate([phi, phi], axis=1)
        X, valid = self._polish(self._to_pose(phi, self._positions(phi[:, :modes], bases,
                                                                   lengths),
                                              bases[:, None, 0]), q)
        X, valid = self._sorted(self._deduplicated(X, valid))
        return X[:, :modes], valid[:, :modes]

    def _polish(self, X: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Newton on F for every candidate (N, K, 3); keep those whose residual vanishes."""
        robot = self.robot
        n, k = X.shape[:2]
        flat, joints = X.reshape(-1, 3), np.repeat(q, k, axis=0)
        valid = np.isfinite(flat[:, 0]) & np.isfinite(flat[:, 1]) & np.isfinite(flat[:, 2])
        pose, joints = flat[valid], joints[valid]
        lengths = np.stack([leg.length(joints[:, i]) for i, leg in enumerate(robot.legs)],
                           axis=1)
        squares = lengths**2
        sizes = np.maximum(np.maximum(squares[:, 0], squares[:, 1]), squares[:, 2])
        sizes += robot.length_scale**2
        worst = np.zeros(len(pose))  # the last max |F_i| of each candidate
        active = np.arange(len(pose))
        for step in range(_NEWTON_STEPS + 1):  # until |F| is at rounding level, row by row
            residual = robot.constraint(pose[active], joints[active])
            magnitude = np.abs(residual)
            worst[active] = np.maximum(np.maximum(magnitude[:, 0], magnitude[:, 1]),
                                       magnitude[:, 2])
            unfinished = worst[active] > 1e-14 * sizes[active]
            if step == _NEWTON_STEPS or not unfinished.any():
                break
            active, residual = active[unfinished], residual[unfinished]
            pose[active] -= _solve3(robot.jacobians(pose[active], joints[active])[0], residual)
        converged = worst <= _RESIDUAL_TOL * sizes
        flat = np.full_like(flat, np.nan)
        valid[valid] = converged
        flat[valid] = robot.wrap_poses(pose[converged])
        return flat.reshape(n, k, 3), valid.reshape(n, k)

    def _deduplicated(self, X: np.ndarray, valid: np.ndarray):
        """Invalidate every solution that repeats an earlier one in its row."""
        scale = np.array([self.robot.length_scale, self.robot.length_scale, 1.0])
        for j in range(1, X.shape[1]):
            for i in range(j):
                rows = np.flatnonzero(valid[:, i] & valid[:, j])
                delta = X[rows, j] - X[rows, i]
                delta[:, 2] = np.angle(np.exp(1j * delta[:, 2]))  # phi modulo 2 pi
                valid[rows[np.max(np.abs(delta) / scale, axis=1) < _DUPLICATE_TOL], j] = False
        X[~valid] = np.nan
        return X, valid

    @staticmethod
    def _sorted(data: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        X, valid = data
        order = np.argsort(np.where(valid, X[..., 2], np.inf), axis=1, kind="stable")
        X = np.take_along_axis(X, order[..., None], axis=1)
        return X, np.take_along_axis(valid, order, axis=1)


def planar(robot, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every assembly mode of a planar platform (see :class:`PlanarDirect`)."""
    solver = robot.__dict__.get("_planar_direct")
    if solver is None:
        solver = PlanarDirect(robot)
        robot.__dict__["_planar_direct"] = solver
    return solver(q)


# ------------------------------------------------------------------- the spatial search
_SPATIAL_STEPS = 40
_SPATIAL_TOL = 1e-12  # accepted |F_i| / d_i^2 of a polished root
_SPATIAL_DUPLICATE = 1e-8  # two roots closer than this (relative) are one


def _spatial_seeds(robot, q: np.ndarray) -> np.ndarray:
    """(N, S, 6) starting poses: the platform centred over the base's centroid at the height
    that its mean leg length allows, above and below, at a grid of orientations."""
    points, lengths = _legs(robot, q)
    centre = points.mean(axis=1)
    attach = np.asarray(robot.attach, dtype=float)
    spread = np.linalg.norm(points - centre[:, None], axis=2).mean(axis=1) - np.linalg.norm(
        attach - attach.mean(axis=0), axis=1).mean()
    height = np.sqrt(np.maximum(lengths.mean(axis=1) ** 2 - spread**2, 0.0)) + 1e-3 * (
        1.0 + lengths.mean(axis=1))
    tilt = np.radians(30.0)
    orientations = [(0.0, 0.0, y) for y in np.radians(np.arange(0, 360, 60)) - np.pi]
    orientations += [(r, p, y) for r in (-tilt, tilt) for p in (-tilt, tilt)
                     for y in (0.0, np.pi)]
    seeds = []
    for side in (1.0, -1.0):
        for roll, pitch, yaw in orientations:
            X = np.empty((len(q), 6))
            X[:, :2] = centre[:, :2] - attach.mean(axis=0)[:2]
            X[:, 2] = centre[:, 2] + side * height
            X[:, 3:] = (roll, pitch, yaw)
            seeds.append(X)
    return np.stack(seeds, axis=1)


def spatial(robot, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Assembly modes of a spatial platform *found* by damped Newton from fixed seeds: X
    (N, K, 6) with K = ``robot.max_assembly_modes``, sorted by descending z, and the mask
    (N, K). Not a proof that there are no others."""
    q = np.asarray(q, dtype=float)
    N, K = len(q), robot.max_assembly_modes
    seeds = _spatial_seeds(robot, q)
    S = seeds.shape[1]
    X = seeds.reshape(-1, 6).copy()
    joints = np.repeat(q, S, axis=0)
    lengths = np.stack([leg.length(joints[:, i]) for i, leg in enumerate(robot.legs)], axis=1)
    scale = np.max(lengths**2, axis=1)
    alive = np.all(np.isfinite(X), axis=1) & np.all(np.isfinite(joints), axis=1)
    for _ in range(_SPATIAL_STEPS):
        rows = np.flatnonzero(alive)
        if not rows.size:
            break
        F = robot.constraint(X[rows], joints[rows])
        A, _ = robot.jacobians(X[rows], joints[rows])
        done = np.max(np.abs(F), axis=1) <= _SPATIAL_TOL * scale[rows]
        rows, F, A = rows[~done], F[~done], A[~done]
        if not rows.size:
            break
        try:
            step = np.linalg.solve(A, F[..., None])[..., 0]
        except np.linalg.LinAlgError:
            step = np.linalg.lstsq(A.reshape(-1, 6), F.reshape(-1), rcond=None)[0]
        step = np.nan_to_num(step, nan=0.0, posinf=0.0, neginf=0.0)
        # damping: no step longer than a tenth of the legs in position or 0.3 rad in angle
        size = np.maximum(np.max(np.abs(step[:, :3]), axis=1) / (0.1 * np.sqrt(scale[rows])),
                          np.max(np.abs(step[:, 3:]), axis=1) / 0.3)
        X[rows] -= step / np.maximum(size, 1.0)[:, None]
    F = robot.constraint(X, joints)
    found = np.all(np.isfinite(X), axis=1) & (np.max(np.abs(F), axis=1) <= _SPATIAL_TOL * scale)
    X = np.where(found[:, None], X, np.nan)
    X[:, 3:] = np.where(found[:, None], np.angle(np.exp(1j * X[:, 3:])), np.nan)
    X = X.reshape(N, S, 6)
    found = found.reshape(N, S)
    out = np.full((N, K, 6), np.nan)
    valid = np.zeros((N, K), dtype=bool)
    length_scale = robot.length_scale
    for n in np.flatnonzero(found.any(axis=1)):  # a few roots per row: de-duplicate them
        roots = X[n, found[n]]
        roots = roots[np.argsort(-roots[:, 2], kind="stable")]
        kept: list[np.ndarray] = []
        for root in roots:
            if all(np.max(np.abs(np.r_[(root[:3] - k[:3]) / length_scale,
                                       np.angle(np.exp(1j * (root[3:] - k[3:])))]))
                   > _SPATIAL_DUPLICATE for k in kept):
                kept.append(root)
        kept = kept[:K]
        out[n, :len(kept)] = kept
        valid[n, :len(kept)] = True
    return out, valid
