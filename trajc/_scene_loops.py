"""trajc.scene_kernel's compiled loops (numba; compiled on first use, cached on disk). The
scene comes as `scene_kernel.Packed.arrays`: tuples (chain, spheres, clusters, obstacles,
pairs) of arrays in Packed's order; see that module for what the loops compute."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

FIXED, REVOLUTE, PRISMATIC = 0, 1, 2
BOX, CYLINDER, SPHERE, MESH = 0, 1, 2, 3


@njit(cache=True)
def _product(left, right, out):
    """out (3, 3) = left (3, 3) · right (3, 3), each entry's sum in index order."""
    for a in range(3):
        for b in range(3):
            out[a, b] = (left[a, 0] * right[0, b] + left[a, 1] * right[1, b]) + left[a, 2] * right[
                2, b
            ]


@njit(cache=True)
def _turned(rot, v, out, add):
    """out (3,) = add (3,) + rot (3, 3) · v (3,)."""
    for a in range(3):
        out[a] = add[a] + ((rot[a, 0] * v[0] + rot[a, 1] * v[1]) + rot[a, 2] * v[2])


@njit(cache=True)
def _place(q, chain, rot, pos, work_rot, work_pos, values, turn):
    """Every link's rotation rot (L, 3, 3) and position pos (L, 3), base frame, at one
    configuration q (n_joints,): the chain frames (`_frames`), then each link's frame and
    offset."""
    _frames(q, chain, work_rot, work_pos, values, turn)
    frame, link_offset, shifted = chain[8:]
    for link in range(len(frame)):
        f = frame[link]
        if shifted[link]:
            off = link_offset[link]
            _turned(work_rot[f], off[:3, 3], pos[link], work_pos[f])
            _product(work_rot[f], off[:3, :3], rot[link])
        else:
            for a in range(3):  # entry by entry: a slice assignment costs seconds to compile
                pos[link, a] = work_pos[f, a]
                for b in range(3):
                    rot[link, a, b] = work_rot[f, a, b]


@njit(cache=True)
def _frames(q, chain, work_rot, work_pos, values, turn):
    """The chain frames at one configuration q (n_joints,) (work_rot (J + 1, 3, 3),
    work_pos (J + 1, 3): the base's, then each joint's: its origin, then its rotation about
    or translation along its axis, Rodrigues' R₀ + sin θ·R₀K + (1 − cos θ)·R₀K²; the last
    the tool link's). values (J,), turn (3, 3): work arrays."""
    kind, offset, rotation, terms, axis, column, mimic, gain = chain[:8]
    n_chain = len(kind)
    for c in range(n_chain):
        values[c] = q[column[c]] if column[c] >= 0 else 0.0
    for m in range(len(mimic)):
        values[mimic[m, 0]] = gain[m, 0] * q[mimic[m, 1]] + gain[m, 1]
    for a in range(3):
        for b in range(3):
            work_rot[0, a, b] = 1.0 if a == b else 0.0
        work_pos[0, a] = 0.0
    for i in range(n_chain):
        _turned(work_rot[i], offset[i], work_pos[i + 1], work_pos[i])
        if kind[i] == REVOLUTE:
            s = math.sin(values[i])
            v = 1.0 - math.cos(values[i])
            for a in range(3):
                for b in range(3):
                    turn[a, b] = (terms[i, 0, a, b] + s * terms[i, 1, a, b]) + v * terms[i, 2, a, b]
            _product(work_rot[i], turn, work_rot[i + 1])
        else:
            _product(work_rot[i], rotation[i], work_rot[i + 1])
        if kind[i] == PRISMATIC:
            for a in range(3):
                work_pos[i + 1, a] += values[i] * (
                    (work_rot[i + 1, a, 0] * axis[i, 0] + work_rot[i + 1, a, 1] * axis[i, 1])
                    + work_rot[i + 1, a, 2] * axis[i, 2]
                )


@njit(cache=True)
def _tool_travel(start, end, pieces, tool, chain):
    """How far the point `tool` (3,) of the tool link moves along each straight edge from
    start[k] to end[k] (K, n_joints), m: the sum of its straight steps between pieces + 1
    evenly spaced configurations, the ends included (K,)."""
    n_chain = len(chain[0])
    work_rot, work_pos = np.empty((n_chain + 1, 3, 3)), np.empty((n_chain + 1, 3))
    values, turn = np.empty(n_chain), np.empty((3, 3))
    q, at = np.empty(start.shape[1]), np.empty((2, 3))  # the point now (row s % 2), before
    out = np.zeros(len(start))
    for k in range(len(start)):
        for s in range(pieces + 1):
            f = s / pieces
            for j in range(len(q)):
                q[j] = start[k, j] + f * (end[k, j] - start[k, j])
            _frames(q, chain, work_rot, work_pos, values, turn)
            _turned(work_rot[n_chain], tool, at[s % 2], work_pos[n_chain])
            if s > 0:
                out[k] += _apart(at, s % 2, at, 1 - s % 2)
    return out


@njit(cache=True)
def _place_points(rot, pos, link, local, lo, hi, out):
    """Rows lo … hi − 1 of local (X, 3), points of link `link`, placed into the same rows of
    out: pos + R₀·x + R₁·y + R₂·z (sphere_gaps._apply's order)."""
    for s in range(lo, hi):
        for a in range(3):
            out[s, a] = (
                (pos[link, a] + rot[link, a, 0] * local[s, 0]) + rot[link, a, 1] * local[s, 1]
            ) + rot[link, a, 2] * local[s, 2]


@njit(cache=True)
def _distance(o, points, i, obstacles):
    """Signed distance (m) of base-frame point points[i] to obstacle o: trajc.geometry's
    closed forms in the obstacle's frame; a mesh's, the least over its cover's spheres."""
    kind, aligned, rot, trans, size, cover_first, cover_centres, cover_radii, _ = obstacles
    dx = points[i, 0] - trans[o, 0]
    dy = points[i, 1] - trans[o, 1]
    dz = points[i, 2] - trans[o, 2]
    if aligned[o]:
        x, y, z = dx, dy, dz
    else:
        x = (dx * rot[o, 0, 0] + dy * rot[o, 1, 0]) + dz * rot[o, 2, 0]
        y = (dx * rot[o, 0, 1] + dy * rot[o, 1, 1]) + dz * rot[o, 2, 1]
        z = (dx * rot[o, 0, 2] + dy * rot[o, 1, 2]) + dz * rot[o, 2, 2]
    k = kind[o]
    if k == BOX:
        q0 = abs(x) - size[o, 0]
        q1 = abs(y) - size[o, 1]
        q2 = abs(z) - size[o, 2]
        m0, m1, m2 = max(q0, 0.0), max(q1, 0.0), max(q2, 0.0)
        outside = math.sqrt((m0 * m0 + m1 * m1) + m2 * m2)
        return outside + min(max(max(q0, q1), q2), 0.0)
    if k == CYLINDER:
        radial = math.hypot(x, y) - size[o, 0]
        axial = abs(z) - size[o, 1]
        outside = math.hypot(max(radial, 0.0), max(axial, 0.0))
        return outside + min(max(radial, axial), 0.0)
    if k == SPHERE:
        return math.sqrt((x * x + y * y) + z * z) - size[o, 0]
    least = np.inf
    for c in range(cover_first[o], cover_first[o + 1]):
        ex = x - cover_centres[c, 0]
        ey = y - cover_centres[c, 1]
        ez = z - cover_centres[c, 2]
        d = math.sqrt((ex * ex + ey * ey) + ez * ez) - cover_radii[c]
        if d < least:
            least = d
    return least


@njit(cache=True)
def _apart(a, i, b, j):
    """|a[i] − b[j]| for rows of (X, 3) arrays: √((x·x + y·y) + z·z) (sphere_gaps.distance's
    order)."""
    x = a[i, 0] - b[j, 0]
    y = a[i, 1] - b[j, 1]
    z = a[i, 2] - b[j, 2]
    return math.sqrt((x * x + y * y) + z * z)


@njit(cache=True)
def _rows(q, obstacle_below, pair_below, stop, slack, scene):
    """Per configuration q[k] (`_row`): its gaps, obstacle_out[k] (O, L) and pair_out[k]
    (P,); with `stop`, only whether it is free, ok[k] (the gaps are then work rows, (1, O,
    L) and (1, P))."""
    n, n_links, n_obstacles, n_pairs = len(q), len(scene[0][8]), len(scene[3][0]), len(scene[4][0])
    obstacle_out = np.empty((1 if stop else n, n_obstacles, n_links))
    pair_out = np.empty((1 if stop else n, n_pairs))
    ok = np.ones(n, dtype=np.bool_)
    work = _work(scene)
    for k in range(n):
        w = 0 if stop else k
        ok[k] = _row(
            q[k], obstacle_below, pair_below, stop, slack, scene, work, obstacle_out[w], pair_out[w]
        )
    return ok, obstacle_out, pair_out


@njit(cache=True)
def _place_link(rot, pos, link, scene, at, cluster_at):
    """Link `link`'s spheres (into at) and its clusters' bounding spheres' centres (into
    cluster_at) placed."""
    first, centres = scene[1][0], scene[1][1]
    cluster_first, cluster_centre = scene[2][0], scene[2][2]
    _place_points(rot, pos, link, centres, first[link], first[link + 1], at)
    lo, hi = cluster_first[link], cluster_first[link + 1]
    _place_points(rot, pos, link, cluster_centre, lo, hi, cluster_at)


@njit(cache=True)
def _least_pair(a, b, scene, bound, at, cluster_at, slack, stop, below):
    """The least gap between the spheres of links a and b (placed: at, cluster_at), through
    their clusters (see `_rows`); with `stop`, any gap below `below` as soon as found."""
    radii, bound_radius = scene[1][2], scene[1][4]
    cluster_first, members, cluster_radius = scene[2][0], scene[2][1], scene[2][3]
    width = members.shape[1]
    g = np.inf
    for ca in range(cluster_first[a], cluster_first[a + 1]):
        near = (_apart(cluster_at, ca, bound, b) - cluster_radius[ca]) - bound_radius[b]
        if near - slack >= g:
            continue
        for cb in range(cluster_first[b], cluster_first[b + 1]):
            apart = _apart(cluster_at, ca, cluster_at, cb) - cluster_radius[ca]
            if apart - cluster_radius[cb] - slack >= g:
                continue
            for i in range(width):
                si = members[ca, i]
                if i > 0 and si == members[ca, 0]:  # a short cluster's padding
                    break
                if (_apart(at, si, bound, b) - radii[si]) - bound_radius[b] >= g:
                    continue
                for j in range(width):
                    sj = members[cb, j]
                    if j > 0 and sj == members[cb, 0]:
                        break
                    d = (_apart(at, si, at, sj) - radii[si]) - radii[sj]
                    if d < g:
                        g = d
            if stop and g < below:
                return g
    return g


@njit(cache=True)
def _work(scene):
    """`_row`'s work arrays: (rot, pos, chain rot, chain pos, values, turn, bound, spheres
    placed, clusters placed, placed flags)."""
    chain, spheres, clusters = scene[0], scene[1], scene[2]
    n_links, n_chain = len(chain[8]), len(chain[0])
    return (
        np.empty((n_links, 3, 3)),
        np.empty((n_links, 3)),
        np.empty((n_chain + 1, 3, 3)),
        np.empty((n_chain + 1, 3)),
        np.empty(n_chain),
        np.empty((3, 3)),
        np.empty((n_links, 3)),
        np.empty((len(spheres[2]), 3)),
        np.empty((len(clusters[3]), 3)),
        np.zeros(n_links, dtype=np.bool_),
    )


@njit(cache=True)
def _row(qk, obstacle_below, pair_below, stop, slack, scene, work, obstacle_out, pair_out):
    """One configuration qk's gaps into obstacle_out (O, L) and pair_out (P,): per obstacle
    and link the bounding sphere's gap, or below obstacle_below the least of the link's
    spheres'; per pair the bounding spheres' gap, or below pair_below the least of their
    sphere pairs'. With `stop`, False at its first gap below the thresholds (the outputs
    then partly written). Returns whether it is free (the thresholds kept).

    A link's spheres are looked at through its clusters (trajc.sphere_clusters: a
    cluster's bounding sphere's gap is a lower bound of its members'): a cluster whose
    bound is no less than the least found so far (less `slack`, m, for rounding) cannot
    hold a smaller one, and is passed over; for a pair, a cluster, then a member, whose gap
    to the other link's bounding sphere is no less, and a cluster pair whose bounds' gap is
    no less. The leasts are those of every sphere (a least is exact whatever subset holds
    it). A link's spheres and clusters are placed once a configuration, where looked at."""
    chain, spheres, clusters, obstacles, pairs = scene
    radii, bound_centre, bound_radius = spheres[2], spheres[3], spheres[4]
    cluster_first, members, cluster_radius = clusters[0], clusters[1], clusters[3]
    kind, cleared = obstacles[0], obstacles[8]
    pair_a, pair_b = pairs
    rot, pos, work_rot, work_pos, values, turn, bound, at, cluster_at, placed = work
    n_links, width = len(chain[8]), members.shape[1]
    _place(qk, chain, rot, pos, work_rot, work_pos, values, turn)
    for link in range(n_links):
        _place_points(rot, pos, link, bound_centre, link, link + 1, bound)
        placed[link] = False
    free = True
    for o in range(len(kind)):
        for link in range(n_links):
            if cleared[o, link]:
                obstacle_out[o, link] = np.inf
                continue
            g = _distance(o, bound, link, obstacles) - bound_radius[link]
            if g < obstacle_below:  # the link's spheres, through its clusters
                if not placed[link]:
                    _place_link(rot, pos, link, scene, at, cluster_at)
                    placed[link] = True
                g = np.inf
                for c in range(cluster_first[link], cluster_first[link + 1]):
                    if _distance(o, cluster_at, c, obstacles) - cluster_radius[c] - slack >= g:
                        continue
                    for m in range(width):
                        s = members[c, m]
                        if m > 0 and s == members[c, 0]:  # a short cluster's padding
                            break
                        d = _distance(o, at, s, obstacles) - radii[s]
                        if d < g:
                            g = d
                    if stop and g < obstacle_below:
                        return False
                free = free and g >= obstacle_below
            obstacle_out[o, link] = g
    for p in range(len(pair_a)):
        a, b = pair_a[p], pair_b[p]
        g = (_apart(bound, a, bound, b) - bound_radius[a]) - bound_radius[b]
        if g < pair_below:  # the two links' sphere pairs, through their clusters
            for link in (a, b):
                if not placed[link]:
                    _place_link(rot, pos, link, scene, at, cluster_at)
                    placed[link] = True
            g = _least_pair(a, b, scene, bound, at, cluster_at, slack, stop, pair_below)
            if stop and g < pair_below:
                return False
            free = free and g >= pair_below
        pair_out[p] = g
    return free


@njit(cache=True)
def _point(start, span, end, steps, e, k, out):
    """Configuration k of edge e into out: numpy's linspace, start + (k·(1/steps))·span, the
    end exactly (trajc.edge_checks.EdgeGrid.at's floats)."""
    if k == steps[e]:
        for j in range(out.shape[0]):
            out[j] = end[e, j]
        return
    s = k * (1.0 / steps[e]) + 0.0
    for j in range(out.shape[0]):
        out[j] = start[e, j] + s * span[e, j]


@njit(cache=True)
def _reach(
    qk, e, link_step, pair_step, margin, slack, certify_slack, full, scene, work, gaps, pairs
):
    """How many steps along edge e the sphere model stays free from configuration qk (−1
    where it is not free there): the least over links of (gap − margin − certify_slack) /
    link_step[e] and over pairs of (gap − certify_slack) / pair_step[e] (a link's gap to a
    fixed obstacle falls by at most its motion, a pair's by their relative motion: see
    trajc.edge_checks.edge_looks)."""
    if not _row(qk, margin, 0.0, full, slack, scene, work, gaps, pairs):
        return -1.0
    least = np.inf
    for link in range(gaps.shape[1]):
        if link_step[e, link] > 0.0:
            g = np.inf
            for o in range(gaps.shape[0]):
                g = min(g, gaps[o, link])
            least = min(least, (g - margin - certify_slack) / link_step[e, link])
    for p in range(len(pairs)):
        if pair_step[e, p] > 0.0:
            least = min(least, (pairs[p] - certify_slack) / pair_step[e, p])
    return np.floor(max(least, 0.0))


@njit(cache=True)
def _settle(settled, k, r):
    """Configurations k − r … k + r of an edge settled (certified free)."""
    hi = len(settled) - 1 if r >= len(settled) else min(len(settled) - 1, k + int(r))
    lo = 0 if r >= len(settled) else max(0, k - int(r))
    for i in range(lo, hi + 1):
        settled[i] = True


@njit(cache=True)
def _bisection(m, order):
    """The first stride's m configurations (m ≥ 2) in the order a collision is found
    soonest: the interior breadth first by halves (the middle, then the quarters' …: an
    edge between free ends collides mostly away from them), then both ends; in order[:m]."""
    lo, hi = np.empty(2 * m, dtype=np.int64), np.empty(2 * m, dtype=np.int64)
    lo[0], hi[0] = 0, m - 1
    head, tail, n = 0, 1, 0
    while head < tail:
        a, b = lo[head], hi[head]
        head += 1
        if b - a >= 2:
            mid = (a + b) // 2
            order[n] = mid
            n += 1
            lo[tail], hi[tail] = a, mid
            lo[tail + 1], hi[tail + 1] = mid, b
            tail += 2
    order[n], order[n + 1] = 0, m - 1
    return order[: n + 2]


@njit(cache=True)
def _walk(
    edges, coarse, known, known_reach, strides, limits, margin, slack, certify_slack, full, scene
):
    """Edge checks (trajc.edge_checks.edge_looks): per edge, its first stride (every
    strides[0]-th configuration and its end) looked at in `_bisection`'s order up to the
    first collision (the rest −1, not looked at), or taken from an earlier look (`known`,
    `known_reach` edge after edge); an edge not `coarse` and free so far then
    looked at every strides[1]-th configuration not yet certified, then at each one left,
    each within `limits` and free, each look certifying its neighbours within its reach.
    Returns free per edge, the first stride's certified steps
    edge after edge, and where each edge's begin."""
    start, span, end, steps, link_step, pair_step = edges
    lower, upper = limits
    # full: False, the row's stop flag, as a value (a constant would compile _row once more)
    n_edges, n_joints = len(steps), start.shape[1]
    first = np.zeros(n_edges + 1, dtype=np.int64)
    for e in range(n_edges):
        first[e + 1] = first[e] + steps[e] // strides[0] + 1 + (steps[e] % strides[0] != 0)
    reach = np.empty(first[-1])
    free = np.ones(n_edges, dtype=np.bool_)
    work = _work(scene)
    gaps = np.empty((len(scene[3][0]), len(scene[0][8])))
    pairs = np.empty(len(scene[4][0]))
    qk = np.empty(n_joints)
    order = np.empty(first[-1], dtype=np.int64)
    used = 0  # of known_reach
    for e in range(n_edges):
        m = first[e + 1] - first[e]
        if known[e]:
            for i in range(m):
                reach[first[e] + i] = known_reach[used + i]
                if known_reach[used + i] < 0.0:
                    free[e] = False
            used += m
        else:
            for i in range(m):  # not looked at (after a collision): −1 (entry by entry: a
                reach[first[e] + i] = -1.0  # slice assignment costs seconds of compile)
            for i in _bisection(m, order):
                _point(start, span, end, steps, e, min(i * strides[0], steps[e]), qk)
                r = _reach(
                    qk, e, link_step, pair_step, margin, slack, certify_slack, full, scene, work,
                    gaps, pairs,
                )  # fmt: skip
                reach[first[e] + i] = r
                if r < 0.0:
                    free[e] = False
                    break
        if coarse[e] or not free[e]:
            continue
        settled = np.zeros(steps[e] + 1, dtype=np.bool_)
        for i in range(first[e + 1] - first[e]):
            _settle(settled, min(i * strides[0], steps[e]), reach[first[e] + i])
        for stride in (strides[1], 1):  # every strides[1]-th not yet settled, then the rest
            for k in range(0, steps[e] + 1, stride):
                if settled[k]:
                    continue
                _point(start, span, end, steps, e, k, qk)
                inside = True
                for j in range(n_joints):
                    inside = inside and lower[j] <= qk[j] <= upper[j]
                r = -1.0
                if inside:
                    r = _reach(
                        qk, e, link_step, pair_step, margin, slack, certify_slack, full, scene,
                        work, gaps, pairs,
                    )  # fmt: skip
                if r < 0.0:
                    free[e] = False
                    break
                _settle(settled, k, r)
            if not free[e]:
                break
    return free, reach, first
