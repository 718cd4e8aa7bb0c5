"""The geometric and topological checks of a coarse decomposition, as array code."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import CaseError
from ..input.model import Case
from .geometry import COINCIDENT, _domain_size, _extents, _fmt_xy, _Geometry, _index_dtype

if TYPE_CHECKING:
    from .coarse import _IdLookup, _Patches


#: A patch whose area is below this fraction of the bounding box area is degenerate.
DEGENERATE_AREA = 1e-12


#: The coverage check looks this fraction of the way from the middle of a
#: boundary edge towards its patch's centroid.
INSIDE_STEP = 1e-4


#: Candidate pairs tested per array pass in the geometric checks (bounds memory).
PAIR_CHUNK = 1 << 20


#: Sorted edge keys made per pass in ``unique_edges`` (bounds memory).
KEY_CHUNK = 1 << 20

#: ``check_overlaps`` looks for short sides only in triangles of small area
#: (and four-corner patches); the tests turn it off to compare.
SHORT_SIDES_BY_AREA = True

#: ``unique_edges`` sorts the side keys with their direction and payload
#: packed in when all fit in this many bits (an unsigned 64-bit key), else
#: argsorts the keys alone (the tests lower it to check that path).
PACKED_KEY_BITS = 64


class _Checker:
    """The validation steps, sharing the case for error locations."""

    def __init__(self, case: Case, pt: _Patches) -> None:
        self.case = case
        self.pt = pt
        self.warnings: list[str] = []
        self.areas = None                 # the patches' signed areas, from orient
        shapes = {(e.divisions, e.layers) for e in case.entries}
        self.uniform = next(iter(shapes)) if len(shapes) == 1 else None
        #: quad patches (shape (n, 0)) have n divisions on all four sides
        self.any_quad = any(e.kind == "quad" for e in case.entries)

    # -- locating errors -------------------------------------------------
    def label(self, p: int) -> str:
        entry = self.case.entries[int(self.pt.entry[p])]
        return f"{entry.label}[{int(self.pt.position[p])}]"

    def error_at(self, p: int, message: str, field: str | None = None) -> CaseError:
        entry = self.case.entries[int(self.pt.entry[p])]
        i = int(self.pt.position[p])
        if field == "divisions":
            key = entry.key + ("divisions",)
        elif field is None or entry.form == "loop":
            key = entry.patch_key(i)
        else:
            key = entry.key + (field, i)
        return self.case.error(message, key)

    # -- steps -----------------------------------------------------------
    def derive_cut_vertices(self):
        """Give coordinates to ring cut vertices that have none.

        The cut vertex on ``a -> n3`` sits at fraction ``L/n`` from ``a`` (the
        lattice point the paper cuts at).  A derived vertex is a point like any
        other: a later ring may be cut from it, so derivation runs in rounds.
        """
        pt, case = self.pt, self.case
        ids, xy = case.point_ids, case.point_xy
        ring = np.flatnonzero(pt.is_ring)
        if not ring.size:            # fans only (a converted mesh): nothing to derive
            return ids, xy, np.zeros(0, dtype=np.int64)
        frac = pt.layers[ring] / pt.divisions[ring]
        derived_all = []
        pending = np.ones(ring.size, dtype=bool)
        while True:
            known = lambda a: np.isin(a, ids)  # noqa: E731
            need = pending & ~(known(pt.c3[ring]) & known(pt.c4[ring]))
            ready = need & known(pt.n1[ring]) & known(pt.n2[ring]) & known(pt.n3[ring])
            pending &= need
            if not ready.any():
                break
            r = ring[ready]
            f = frac[ready][:, None]
            apex = xy[np.searchsorted(ids, pt.n3[r])]
            cand_ids = np.concatenate([pt.c3[r], pt.c4[r]])
            cand_xy = np.concatenate([
                xy[np.searchsorted(ids, pt.n1[r])] * (1 - f) + apex * f,
                xy[np.searchsorted(ids, pt.n2[r])] * (1 - f) + apex * f,
            ])
            cand_patch = np.concatenate([r, r])
            cand_field = np.repeat(["N3", "N4"], r.size)
            new = ~np.isin(cand_ids, ids)
            cand_ids, cand_xy = cand_ids[new], cand_xy[new]
            cand_patch, cand_field = cand_patch[new], cand_field[new]
            uniq, first, inverse = np.unique(cand_ids, return_index=True,
                                             return_inverse=True)
            size = _domain_size(np.concatenate([xy, cand_xy]))
            gap = np.abs(cand_xy - cand_xy[first][inverse]).max(axis=1)
            bad = np.flatnonzero(gap > COINCIDENT * size)
            if bad.size:
                b = int(bad[0])
                a = int(first[inverse[b]])
                raise self.error_at(
                    int(cand_patch[b]),
                    f"cut vertex {cand_ids[b]} is derived at "
                    f"{_fmt_xy(cand_xy[b])} here but at {_fmt_xy(cand_xy[a])} as "
                    f"{cand_field[a]} of {self.label(int(cand_patch[a]))}; give it "
                    f"coordinates in points or make the layers agree",
                    str(cand_field[b]))
            order = np.argsort(np.concatenate([ids, uniq]), kind="stable")
            xy = np.concatenate([xy, cand_xy[first]])[order]
            ids = np.concatenate([ids, uniq])[order]
            derived_all.append(uniq)
        derived = np.sort(np.concatenate(derived_all)) if derived_all else \
            np.zeros(0, dtype=np.int64)
        return ids, xy, derived

    def check_known(self, lookup: "_IdLookup") -> tuple[np.ndarray, np.ndarray]:
        """Refuse unknown point ids; index the known ones.

        Returns ``(point_of_corner, apex)``: (P, 4) indices into the ids of
        every patch's N1, N2, N4, N3, and (P,) of its n3 (-1 where a ring has
        none), both ``lookup.dtype``.
        """
        pt = self.pt
        ring = pt.is_ring
        point_of_corner = np.empty((pt.n1.size, 4), dtype=lookup.dtype)
        known = set()                     # fields whose every id was found

        def look(field, values, out=None):
            index = lookup(values, out)
            if lookup.all_known:
                known.add(field)
            return index

        n1, n2 = look("n1", pt.n1, point_of_corner[:, 0]), look("n2", pt.n2, point_of_corner[:, 1])
        n3 = look("n3", pt.n3)
        # A fan's cut vertices repeat its n3: one look-up serves all three.
        same = lambda values: values is pt.n3 or np.array_equal(values, pt.n3)  # noqa: E731
        c3 = n3 if same(pt.c3) else look("N3", pt.c3)
        c4 = n3 if same(pt.c4) else look("N4", pt.c4)
        any_ring = bool(ring.any())
        # Cut vertices first: their message says how to give them coordinates.
        for field, values, index, applies in (
            ("N3", pt.c3, c3, ring), ("N4", pt.c4, c4, ring),
            ("n1", pt.n1, n1, None), ("n2", pt.n2, n2, None),
            ("n3", pt.n3, n3, (~ring | (pt.n3 >= 0)) if any_ring else None),
        ):
            if field in ("N3", "N4") and not any_ring or field in known:
                continue
            unknown = index < 0
            if applies is not None:
                unknown &= applies
            bad = np.flatnonzero(unknown)
            if bad.size:
                p = int(bad[0])
                what = f"unknown point id {values[p]}"
                if field in ("N3", "N4"):
                    what += (" (a cut vertex without coordinates is derived from "
                             "n1, n2 and n3, which must all be known)"
                             if pt.n3[p] >= 0 else
                             "; give it coordinates in points or give the ring's "
                             "apex n3 so it can be derived")
                raise self.error_at(p, what, field)
        point_of_corner[:, 2], point_of_corner[:, 3] = c4, c3
        return point_of_corner, n3

    def orient(self, point_of_corner, ids, xy):
        """Turn clockwise patches round; refuse degenerate and non-convex ones.

        point_of_corner : (P, 4) indices into ``ids`` of N1, N2, N4, N3.
        Returns the same, counter-clockwise, and the patches' corner
        coordinates (:class:`_Geometry`, counter-clockwise too);
        ``self.reoriented`` marks the patches that were turned.
        """
        pt = self.pt
        geometry = _Geometry(xy, point_of_corner)
        area = geometry.areas()
        width, height = _extents(xy) if xy.shape[0] else (0.0, 0.0)
        box = width * height                            # of all the case's points
        tiny = np.abs(area) <= DEGENERATE_AREA * max(box, np.finfo(float).tiny)
        bad = np.flatnonzero(tiny)
        if bad.size:
            p = int(bad[0])
            kind = ("quad" if pt.is_quad[p] else "trapezium") if pt.is_ring[p] else "triangle"
            corner_ids = ids[point_of_corner[p]]
            shown = ", ".join(str(int(i)) for i in
                              (corner_ids if pt.is_ring[p] else corner_ids[:3]))
            why = "collinear or coincide" if kind != "quad" else \
                "collinear or coincide, or two of its sides cross"
            raise self.error_at(p, f"{kind} ({shown}) has zero area (its corners are "
                                   f"{why})")
        clockwise = area < 0
        self.areas = area               # (their signs before turning: only |area| is used)
        del tiny
        self.reoriented = clockwise
        if clockwise.any():
            point_of_corner = point_of_corner.copy()
            point_of_corner[clockwise] = point_of_corner[clockwise][:, [1, 0, 3, 2]]
            geometry.turn(clockwise)
            which = np.flatnonzero(clockwise)
            shown = ", ".join(self.label(int(p)) for p in which[:6])
            more = f" and {which.size - 6} more" if which.size > 6 else ""
            self.warnings.append(
                f"{which.size} clockwise patch{'es' if which.size > 1 else ''} "
                f"reoriented counter-clockwise: {shown}{more}")
        # A ring's lattice is a bilinear map of its corners: it needs a convex quad.
        ring = np.flatnonzero(pt.is_ring)
        if ring.size:
            q = geometry.corner_xy(ring)
            e = np.roll(q, -1, axis=1) - q
            prev = np.roll(e, 1, axis=1)
            turn = prev[..., 0] * e[..., 1] - prev[..., 1] * e[..., 0]
            length = np.linalg.norm(e, axis=2)
            scale = length * np.roll(length, 1, axis=1)
            concave = (turn <= 1e-9 * scale).any(axis=1)
            bad = np.flatnonzero(concave)
            if bad.size:
                p = int(ring[bad[0]])
                shown = ", ".join(map(str, ids[point_of_corner[p]].tolist()))
                if pt.is_quad[p]:
                    raise self.error_at(
                        p, f"quad with nodes {shown} is not strictly convex (a corner "
                           f"angle of 180 degrees or more, or its sides cross); each "
                           f"quad becomes a bilinear grid, which needs a convex "
                           f"quadrilateral")
                raise self.error_at(
                    p, f"trapezium N1 N2 N4 N3 = ({shown}) is not strictly convex; its "
                       f"cut vertices N3/N4 must lie across from the base so the four "
                       f"corners make a convex quadrilateral", "N3")
        return point_of_corner, geometry

    def side_divisions(self, sides: np.ndarray) -> np.ndarray:
        """Divisions of real sides given as flat indices ``4 p + k`` (n, L, n - L, L by k).

        A read-only broadcast when every side has the same count.
        """
        pt = self.pt
        if self.uniform is not None:              # one (n, L) for every patch
            n, L = self.uniform
            if n == L or L == 0:                  # triangles, quads: every real side has n
                return np.broadcast_to(np.int64(n), sides.shape)
            return np.array([n, L, n - L, L], dtype=np.int64)[sides & 3]
        k, p = sides & 3, sides >> 2
        n, L = pt.divisions[p], pt.layers[p]
        if self.any_quad:                         # a quad's sides all have n
            return np.where((k == 0) | pt.is_quad[p], n, np.where(k == 2, n - L, L))
        return np.where(k == 0, n, np.where(k == 2, n - L, L))

    def unique_edges(self, corners, vertex_ids):
        """Unique coarse edges; check each is shared by <= 2 patches consistently.

        Returns ``edges, edge_divisions, patch_edges, forward, counts`` as in
        :class:`Topology` (counts: patches per edge, int8) and the boundary sides,
        flat indices ``4 p + k`` of the sides whose edge is in one patch only,
        increasing.
        """
        pt = self.pt
        n_p, n_v = corners.shape[0], vertex_ids.size
        bits = max(1, int(n_v - 1).bit_length())     # n_v < 2^31: a key fits int64
        div = (pt.divisions, pt.layers, pt.divisions - pt.layers, pt.layers)
        if self.any_quad:                         # a quad's sides all have n
            side_l = np.where(pt.is_quad, pt.divisions, pt.layers)
            div = (pt.divisions, side_l, pt.divisions - pt.layers, side_l)
        # The real sides (a triangle's top has collapsed: 0 divisions), column
        # by column, keyed (low << bits | high): sorting the keys groups sides
        # by edge in (low, high) order.  One argsort of the keys (np.unique
        # would sort again and, without return_inverse, hash); the payload,
        # each side's flat index, cannot share their 64 bits.
        rows = []
        for k in range(4):
            real = div[k] > 0
            rows.append(None if real.all() else np.flatnonzero(real))
        offset = np.cumsum([0] + [n_p if r is None else r.size for r in rows])
        keys = np.empty(int(offset[-1]), dtype=np.int64)
        side_bits = max(1, int(4 * n_p - 1).bit_length())
        packed = 2 * bits + 1 + side_bits <= PACKED_KEY_BITS
        small = _index_dtype(4 * n_p)
        side = np.empty(keys.size, dtype=small)          # 4 p + k of each key
        forward = np.empty((n_p, 4), dtype=bool)
        patch_edges = np.empty((n_p, 4), dtype=small)
        for k, r in enumerate(rows):
            a, b = corners[:, k], corners[:, (k + 1) % 4]
            np.less(a, b, out=forward[:, k])
            at = slice(offset[k], offset[k + 1])
            if r is None:
                side[at] = np.arange(k, 4 * n_p, 4, dtype=small)
            else:
                a, b = a[r], b[r]
                side[at] = 4 * r + k
                if not r.size:                       # every triangle's top
                    patch_edges[:, k] = -1
                else:
                    collapsed = np.ones(n_p, dtype=bool)
                    collapsed[r] = False
                    patch_edges[collapsed, k] = -1
            key = keys[at]
            np.minimum(a, b, out=key)
            key <<= bits
            key |= np.maximum(a, b)
            if packed:                               # then the side's direction
                key <<= 1
                key |= np.greater(a, b)
        # Structured generators number the sides in long increasing runs,
        # which timsort (kind="stable") merges in near-linear time; other
        # orders sort faster with numpy's default (SIMD) sort.
        descents = np.count_nonzero(keys[1:] < keys[:-1])
        kind = "stable" if descents < keys.size >> 10 else None
        same_direction = False
        if packed:
            # The direction and the payload fit under the key (up to ~2M
            # triangles; unsigned, all 64 bits): sort the keys themselves,
            # which numpy's SIMD sort does ~6x faster than it argsorts them,
            # and no order to gather through.  An edge's forward side comes
            # first; two sides of one direction are neighbours.
            packed_keys = keys.view(np.uint64)
            packed_keys <<= side_bits
            np.bitwise_or(packed_keys, side, out=packed_keys, dtype=np.uint64,
                          casting="unsafe")
            # (numpy sorts int64 ~15 % faster than uint64: flipping the top
            # bit maps the unsigned order onto the signed one)
            packed_keys ^= np.uint64(1 << 63)
            keys.sort(kind=kind)
            packed_keys ^= np.uint64(1 << 63)
            np.bitwise_and(packed_keys, (1 << side_bits) - 1, out=side, casting="unsafe")
            packed_keys >>= side_bits
            same_direction = bool((packed_keys[1:] == packed_keys[:-1]).any())
            packed_keys >>= 1
            del packed_keys
            order = None
        else:
            order = np.argsort(keys, kind=kind)
            side = side[order]                       # sides by edge
        # The first side of each edge in sorted order, and the edges' keys,
        # from the sorted keys (through the order a chunk at a time: a whole
        # sorted copy next to the keys and the order would be the memory
        # peak of the topology).
        n_keys = keys.size
        first_mask = np.empty(n_keys, dtype=bool)
        if order is None:
            first_mask[:1] = True
            np.not_equal(keys[1:], keys[:-1], out=first_mask[1:])
            starts = np.flatnonzero(first_mask)
            uniq = keys[starts]
        else:
            uniq = []
            before = None                            # the previous chunk's last key
            for lo in range(0, n_keys, KEY_CHUNK):
                chunk = keys[order[lo:lo + KEY_CHUNK]]
                at = first_mask[lo:lo + chunk.size]
                at[0] = before is None or chunk[0] != before
                np.not_equal(chunk[1:], chunk[:-1], out=at[1:])
                uniq.append(chunk[at])
                before = chunk[-1]
            uniq = np.concatenate(uniq)
            starts = np.flatnonzero(first_mask)
        del keys, order, first_mask
        edges = np.empty((uniq.size, 2), dtype=_index_dtype(n_v))
        np.right_shift(uniq, bits, out=edges[:, 0])
        np.bitwise_and(uniq, (1 << bits) - 1, out=edges[:, 1])
        del uniq
        # the last side of each edge: just before the next edge's first
        ends = np.empty_like(starts)
        ends[:-1] = starts[1:]
        ends[-1:] = n_keys
        ends -= 1

        def edge_name(e: int) -> str:
            return f"({vertex_ids[edges[e, 0]]}, {vertex_ids[edges[e, 1]]})"

        if starts.size and int((ends - starts).max()) > 1:     # a side between the two
            counts = ends - starts + 1
            e = int(np.flatnonzero(counts > 2)[0])
            ps = np.unique(side[starts[e]:starts[e] + counts[e]] >> 2).tolist()
            raise self.error_at(ps[-1], f"edge {edge_name(e)} is used by {counts[e]} "
                                        f"patches ({', '.join(self.label(p) for p in ps)}); "
                                        f"an edge belongs to at most two")
        # For each edge: the two sides (or the one) mentioning it, in patch order.
        first, last = side[starts], side[ends]
        del side, starts, ends
        shared = first != last
        # (in the index dtype of ``side``: int32 up to 2^29 patches)
        first, last = np.minimum(first, last), np.maximum(first, last)
        counts = shared.astype(np.int8)
        counts += 1
        index = np.arange(counts.size, dtype=patch_edges.dtype)
        flat = patch_edges.ravel()
        flat[first] = index
        flat[last] = index
        del index
        if packed and not same_direction:           # no edge on one side twice
            bad = ()
        else:
            flat_forward = forward.ravel()
            bad = np.flatnonzero(shared & (flat_forward[first] == flat_forward[last]))
        if len(bad):
            e = int(bad[0])
            p, q = int(first[e] >> 2), int(last[e] >> 2)
            raise self.error_at(q, f"{self.label(p)} and {self.label(q)} lie on the "
                                   f"same side of edge {edge_name(e)} (they overlap)")
        first_div = self.side_divisions(first)
        if self.uniform is None or self.uniform[0] != self.uniform[1]:
            # (one count for every real side cannot mismatch)
            mismatch = shared & (first_div != self.side_divisions(last))
            bad = np.flatnonzero(mismatch)
            if bad.size:
                e = int(bad[0])
                p, q = int(first[e] >> 2), int(last[e] >> 2)
                own = [r for r in (q, p) if self.case.entries[int(self.pt.entry[r])].divisions
                       != self.case.divisions]
                raise self.error_at(
                    own[0] if own else q,
                    f"edge {edge_name(e)} has {first_div[e]} divisions in "
                    f"{self.label(p)} but {self.side_divisions(last[e:e + 1])[0]} in "
                    f"{self.label(q)}; a shared edge needs the same count from both sides",
                    "divisions" if own else None)
        single = np.sort(first[~shared]).astype(np.int64)
        return edges, first_div, patch_edges, forward, counts, single

    def boundary_loops(self, corners, single, vertex_ids):
        """Boundary edges (``single``: the sides in one patch only), chained into loops."""
        patch, side = single >> 2, single & 3
        a = corners[patch, side]
        b = corners[patch, (side + 1) & 3]
        boundary = np.stack([a, b], axis=1)
        n_b = boundary.shape[0]
        if n_b == 0:
            raise self.case.error("the patches have no boundary (they cannot close "
                                  "on themselves in the plane)")
        n_v = vertex_ids.size
        out_deg = np.bincount(a, minlength=n_v)
        in_deg = np.bincount(b, minlength=n_v)
        pinched = np.flatnonzero((out_deg > 1) | (out_deg != in_deg))
        if pinched.size:
            v = int(pinched[0])
            p = int(np.flatnonzero((corners == v).any(axis=1))[0])
            raise self.error_at(
                p, f"the boundary passes through point {vertex_ids[v]} "
                   f"{max(out_deg[v], in_deg[v])} times; patches may meet at a "
                   f"point only if they share an edge there (give the two sides "
                   f"distinct ids, as for a crack)")
        # Successor of each boundary edge: the one leaving its end vertex.
        leaving = np.full(n_v, -1, dtype=np.int64)
        leaving[a] = np.arange(n_b)
        nxt = leaving[b]
        # Pointer jumping: every edge learns the smallest edge index on its loop.
        label = np.arange(n_b)
        jump = nxt.copy()
        for _ in range(int(np.ceil(np.log2(max(n_b, 2)))) + 1):
            label = np.minimum(label, label[jump])
            jump = jump[jump]
        heads = label == np.arange(n_b)       # each loop's smallest edge index
        loop = (np.cumsum(heads) - 1)[label]
        return boundary, loop, int(heads.sum()), np.stack([patch, side], axis=1)

    def check_angle_sums(self, corners, vertex_xy, boundary, vertex_ids, geometry,
                         covered_once: bool = False) -> None:
        """Patches around an interior vertex must turn exactly once around it.

        With every patch counter-clockwise and every edge shared at most twice
        on opposite sides, angles summing to 720 degrees (or more) around a
        vertex mean the patches fold over each other there.

        The angles are added up (arctan2) only around boundary vertices and
        the few interior ones :func:`_wraps` cannot settle; around the others
        the sum is 360 degrees times an exact integer count, see there.
        ``covered_once`` (:meth:`covers_once`) implies every verdict: nothing
        to add up.
        """
        if covered_once:
            return
        n_v = vertex_ids.size
        inner = np.ones(n_v, dtype=bool)
        inner[boundary.ravel()] = False
        wraps, summed = _wraps(corners, vertex_xy, geometry)
        summed |= ~inner
        rows = summed[corners[:, 0]]
        for k in (1, 2, 3):
            rows |= summed[corners[:, k]]
        total = _angle_sums(corners, vertex_xy, np.flatnonzero(rows))
        folded = np.flatnonzero(
            (summed & inner & (np.abs(total - 2 * np.pi) > 1e-6))
            | (~inner & (total > 2 * np.pi + 1e-6))
            | (~summed & (wraps != 1)))
        if folded.size:
            v = int(folded[0])
            around = np.flatnonzero((corners == v).any(axis=1))
            if not summed[v]:
                total = _angle_sums(corners, vertex_xy, around)
            p = int(around[-1])
            raise self.error_at(
                p, f"the patches around point {vertex_ids[v]} overlap: their angles "
                   f"there sum to {np.degrees(total[v]):.1f} degrees "
                   f"({'at most ' if not inner[v] else ''}360 expected)")

    def check_overlaps(self, corners, vertex_xy, boundary, owner, vertex_ids,
                       geometry, covered_once: bool = False) -> None:
        """No two patches overlap; no boundary crosses or touches itself.

        The checks above see ids only; these look at coordinates, so that
        patches meeting or overlapping without sharing ids are caught:

        0. no patch side is shorter than the tolerance: its two ids would be
           one place, and every test below would be blind to it;
        1. boundary edges do not cross, and no boundary point lies inside
           another boundary edge (a T-junction: a fan edge along a ring's side
           with different ids).  Boundary edges may coincide only end to end in
           opposite directions, and boundary points may coincide: the faces and
           mouth of a crack, two ids at one place;
        2. just inside every boundary edge no second patch covers the plane
           (a patch or a whole component inside another, boundaries apart).

        ``owner`` (B,) is the patch of each boundary edge.  Candidate pairs
        come from a uniform grid of bounding boxes, so the work grows linearly
        with the boundary for evenly spread geometry.  ``geometry`` holds the
        patches' corner coordinates (:class:`_Geometry`).  ``covered_once``
        (:meth:`covers_once`) skips step 2, which it implies.
        """
        size = _domain_size(vertex_xy)
        tol = COINCIDENT * size
        # A triangle with a side at most tol long has an area of at most
        # tol times its height over 2, and its height is at most the domain's
        # diagonal, sqrt(2) size; its computed area is off by less than
        # 32 eps M^2 (M: the largest |coordinate|).  So only triangles of
        # smaller |area| (and every four-corner patch) may have a short side.
        areas, self.areas = self.areas, None
        rows = None
        if SHORT_SIDES_BY_AREA and areas is not None and geometry.moderate and size > 1e-100:
            big = float(np.abs(vertex_xy).max())
            bound = tol * size + 32 * np.finfo(float).eps * big * big
            may = ~(np.abs(areas) > bound)
            if not geometry.all_triangles:
                may |= ~geometry.triangle
            rows = np.flatnonzero(may)
        del areas
        short = geometry.first_short_side(corners, tol, rows)
        if short is not None:
            p, k, length = short
            ends = vertex_ids[[corners[p, k], corners[p, (k + 1) % 4]]]
            raise self.error_at(
                p, f"the side ({ends[0]}, {ends[1]}) of {self.label(p)} is "
                   f"{length:.3g} long, less than {COINCIDENT:g} of the domain: "
                   f"its two points are one place (give them one id, or move one)")
        geometry.release_sides()        # their last use: not alive next to the boxes
        if covered_once:
            geometry.release()
        else:
            box_lo, box_hi = geometry.boxes()
            geometry.release()          # the coordinates' last use: free them now
        a, b = vertex_xy[boundary[:, 0]], vertex_xy[boundary[:, 1]]
        first, second = self._boundary_pairs(vertex_xy, boundary, tol)
        for lo in range(0, first.size, PAIR_CHUNK):
            self._segment_pairs(first[lo:lo + PAIR_CHUNK], second[lo:lo + PAIR_CHUNK],
                                boundary, owner, vertex_xy, vertex_ids, tol)
        if covered_once:
            return

        # Corners, centroids and side lines only of the patches that matter: the
        # boundary edges' owners here, the candidate coverers below (millions
        # of patches, few near probes).
        owner_xy = vertex_xy[corners[owner]]                      # (B, 4, 2)
        centroid = owner_xy.mean(axis=1)
        middle = 0.5 * (a + b)
        probe = middle + INSIDE_STEP * (centroid - middle)
        normal_o, offset_o = _side_lines(owner_xy)
        # No other patch comes nearer to the probe than the owner's sides.
        margin = 0.5 * INSIDE_STEP * _side_distances(normal_o, offset_o,
                                                     centroid).min(axis=1)
        edge, patch = _points_in_boxes(probe, box_lo, box_hi)
        for lo in range(0, edge.size, PAIR_CHUNK):
            e, q = edge[lo:lo + PAIR_CHUNK], patch[lo:lo + PAIR_CHUNK]
            x, m = probe[e], margin[e, None]
            near = (q != owner[e]) & (x >= box_lo[q] - m).all(axis=1) & \
                (x <= box_hi[q] + m).all(axis=1)
            e, q = e[near], q[near]
            normal_q, offset_q = _side_lines(vertex_xy[corners[q]])
            covered = _side_distances(normal_q, offset_q, probe[e]).min(axis=1) \
                >= -margin[e]
            hit = np.flatnonzero(covered)
            if hit.size:
                e, q = int(e[hit[0]]), int(q[hit[0]])
                p = int(owner[e])
                ids = vertex_ids[boundary[e]]
                raise self.error_at(
                    max(p, q), f"{self.label(min(p, q))} and {self.label(max(p, q))} "
                    f"overlap: {self.label(q)} covers {self.label(p)} just inside its "
                    f"boundary edge ({ids[0]}, {ids[1]}); patches may meet only "
                    f"along their edges")

    def _boundary_pairs(self, vertex_xy, boundary, tol):
        """Candidate pairs (i < j) of boundary edges whose boxes, widened by
        ``tol``, share a grid cell; made once for :meth:`covers_once` and
        :meth:`check_overlaps`."""
        if getattr(self, "_pairs", None) is None:
            a, b = vertex_xy[boundary[:, 0]], vertex_xy[boundary[:, 1]]
            self._pairs = _box_pairs(np.minimum(a, b) - tol, np.maximum(a, b) + tol)
        return self._pairs

    def covers_once(self, vertex_xy, boundary, loop, n_loops, vertex_ids) -> bool:
        """Whether the boundary alone proves that no point is covered twice.

        True when the boundary loops are pairwise disjoint simple polygons
        (no crossing, no point inside another edge, no two distinct
        boundary points at one place: no crack, no touching loops) and
        exactly one of them turns counter-clockwise.  Then, with every patch
        counter-clockwise (``orient``) and every interior edge in two
        patches the opposite ways round (``unique_edges``), the number of
        patches covering a point off the boundary is the sum of the loops'
        winding numbers around it (the patches' boundaries cancel on the
        interior edges), +1 inside the counter-clockwise loop and -1 inside
        each clockwise one: at most 1.  That is what the angle sums and the
        coverage probe of :meth:`check_overlaps` test for (a fold or an
        overlap covers some point twice), so both can be skipped.  A single
        domain with holes -- a converted mesh, an outline's triangles --
        passes; anything else (several components, cracks, any doubt about
        the loops' orientation) goes through the full checks, which also
        name what is wrong.  Never raises.
        """
        if n_loops < 1 or boundary.shape[0] < 3:
            return False
        tol = COINCIDENT * _domain_size(vertex_xy)
        a, b = vertex_xy[boundary[:, 0]], vertex_xy[boundary[:, 1]]
        # a boundary edge too short to test (check_overlaps refuses it, naming it)
        if not (np.hypot(b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]) > tol).all():
            return False
        # twice the signed area of each loop, about the loops' first point
        origin = a[0]
        ax, ay = a[:, 0] - origin[0], a[:, 1] - origin[1]
        bx, by = b[:, 0] - origin[0], b[:, 1] - origin[1]
        twice = np.bincount(loop, weights=ax * by - ay * bx, minlength=n_loops)
        reach = float(np.abs(ax).max() + np.abs(ay).max() + np.abs(bx).max()
                      + np.abs(by).max())
        # rounding of the shoelace sums is below B eps reach^2: far more is sure
        sure = 1e-12 * boundary.shape[0] * reach * reach
        if not (np.abs(twice) > sure).all() or int(np.count_nonzero(twice > 0)) != 1:
            return False
        first, second = self._boundary_pairs(vertex_xy, boundary, tol)
        for lo in range(0, first.size, PAIR_CHUNK):
            if self._segment_pairs(first[lo:lo + PAIR_CHUNK], second[lo:lo + PAIR_CHUNK],
                                   boundary, None, vertex_xy, vertex_ids, tol,
                                   verdict=True):
                return False
        return True

    def _segment_pairs(self, i, j, boundary, owner, vertex_xy, vertex_ids, tol,
                       verdict: bool = False):
        """Refuse crossing, touching or same-way coincident boundary edges i, j.

        With ``verdict``, raise nothing: return whether any pair crosses,
        touches or coincides, or has two distinct end points at one place.
        """
        p0, p1 = vertex_xy[boundary[i, 0]], vertex_xy[boundary[i, 1]]
        q0, q1 = vertex_xy[boundary[j, 0]], vertex_xy[boundary[j, 1]]
        dp, dq = p1 - p0, q1 - q0
        lp, lq = np.hypot(dp[:, 0], dp[:, 1]), np.hypot(dq[:, 0], dq[:, 1])

        def side(o, d, length, x):      # signed distance of x from the line o + t d
            return (d[:, 0] * (x[:, 1] - o[:, 1]) - d[:, 1] * (x[:, 0] - o[:, 0])) / length

        def inside(o, d, length, x):    # x on the segment, away from both ends
            along = ((x - o) * d).sum(axis=1) / length
            return (np.abs(side(o, d, length, x)) <= tol) & (along > tol) & \
                (along < length - tol)

        sq0, sq1 = side(p0, dp, lp, q0), side(p0, dp, lp, q1)
        sp0, sp1 = side(q0, dq, lq, p0), side(q0, dq, lq, p1)
        apart = lambda u, v: (u * v < 0) & (np.abs(u) > tol) & (np.abs(v) > tol)  # noqa: E731
        cross = apart(sq0, sq1) & apart(sp0, sp1)
        # (which point, on which edge) for a point inside the other edge
        touch = np.stack([inside(p0, dp, lp, q0), inside(p0, dp, lp, q1),
                          inside(q0, dq, lq, p0), inside(q0, dq, lq, p1)], axis=1)
        same_way = (np.hypot(*(q0 - p0).T) <= tol) & (np.hypot(*(q1 - p1).T) <= tol)
        if verdict:
            if (cross | touch.any(axis=1) | same_way).any():
                return True
            # distinct ids at one place (a crack's mouth, loops that touch)
            ends = boundary[i], boundary[j]
            for u, pu in ((0, p0), (1, p1)):
                for v, qv in ((0, q0), (1, q1)):
                    near = np.hypot(*(qv - pu).T) <= tol
                    if (near & (ends[0][:, u] != ends[1][:, v])).any():
                        return True
            return False
        bad = np.flatnonzero(cross | touch.any(axis=1) | same_way)
        if not bad.size:
            return
        k = int(bad[0])
        e, f = int(i[k]), int(j[k])
        name = lambda g: "({}, {})".format(*vertex_ids[boundary[g]].tolist())  # noqa: E731
        pe, pf = int(owner[e]), int(owner[f])
        if cross[k]:
            t = sp0[k] / (sp0[k] - sp1[k])
            at = _fmt_xy(p0[k] + t * dp[k])
            raise self.error_at(
                max(pe, pf), f"boundary edge {name(e)} of {self.label(pe)} crosses "
                             f"boundary edge {name(f)} of {self.label(pf)} at {at}: the "
                             f"patches overlap")
        if same_way[k]:
            raise self.error_at(
                max(pe, pf), f"{self.label(pe)} and {self.label(pf)} overlap: their "
                             f"boundary edges {name(e)} and {name(f)} lie on top of each "
                             f"other, the same way round")
        which = int(np.flatnonzero(touch[k])[0])
        point_edge, line_edge = (f, e) if which < 2 else (e, f)
        point = vertex_ids[boundary[point_edge, which % 2]]
        where = _fmt_xy(vertex_xy[boundary[point_edge, which % 2]])
        raise self.error_at(
            int(owner[point_edge]),
            f"point {point} {where} of {self.label(int(owner[point_edge]))} lies inside "
            f"boundary edge {name(line_edge)} of {self.label(int(owner[line_edge]))}, "
            f"not at its ends (a T-junction): patches that meet along a line must "
            f"share the edge, with the same point ids at both ends")


def _angle_sums(corners: np.ndarray, vertex_xy: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Sum of the corner angles (arctan2) at every vertex (V,), over patches ``rows``.

    A vertex's sum is exact (the same additions in the same order as over all
    patches) when ``rows`` holds every patch that has it as a corner.
    """
    c = corners[rows]
    x, y = vertex_xy[c, 0], vertex_xy[c, 1]                 # (R, 4) each
    nxt, prv = [1, 2, 3, 0], [3, 0, 1, 2]
    ax, ay = x[:, nxt] - x, y[:, nxt] - y                   # towards the next corner
    bx, by = x[:, prv] - x, y[:, prv] - y                   # towards the previous
    # A triangle's apex is stored twice (N4 = N3), each copy with one null
    # side: give the whole apex angle to the first copy, nothing to the other.
    tri = c[:, 2] == c[:, 3]
    ax[tri, 2], ay[tri, 2] = ax[tri, 3], ay[tri, 3]
    angle = np.arctan2(ax * by - ay * bx, ax * bx + ay * by)
    angle[tri, 3] = 0.0
    return np.bincount(c.ravel(), weights=angle.ravel(), minlength=vertex_xy.shape[0])


def _wraps(corners: np.ndarray, vertex_xy: np.ndarray, geometry: "_Geometry"):
    """How often the patches' corner angles wrap round each interior vertex.

    Returns ``(wraps, doubtful)``, (V,) int64 and (V,) bool: where a vertex is
    not doubtful, the arctan2 sum of its corner angles is ``2 pi wraps`` to
    within 1e-6, so ``wraps != 1`` is exactly the verdict
    ``|sum - 2 pi| > 1e-6`` -- without an arctan2 per corner.

    Why.  Let every edge at an interior vertex v be shared by two patches on
    opposite sides (``unique_edges`` and ``boundary_loops`` have made sure).
    A corner at v turns from a = (next corner - v) to b = (previous corner -
    v); the patch across the edge towards the next corner has, at v, b' = a,
    the same floating-point subtraction.  So the corners at v form cycles and
    the b's are the a's.  Write the computed angle alpha = arctan2(cross,
    dot) as theta(b) - theta(a) + 2 pi w + delta, with theta in [0, 2 pi) the
    exact direction of a float vector and w an integer: the thetas cancel
    over v, leaving sum(alpha) = 2 pi sum(w) + sum(delta).  If the exact turn
    t = cross(a, b) is positive and the computed cross has its sign, alpha is
    in (0, pi), within ~1e-15 of the true angle, and w = 1 exactly when
    theta(a) >= pi > theta(b) -- a wrap past direction 0 -- else 0.  With d_in
    = v - previous corner (b = -d_in, exactly) and d_out = a this reads: both
    d_in and d_out point into the lower half plane [pi, 2 pi).  A corner is
    trusted when its computed turn exceeds 1e-15 reach^2 (reach >= the L1
    length of any side): the rounding of either cross product is below 3e-16
    reach^2, so both signs are exact and positive.  Summing n angles each
    positive then errs by at most n * 1.5e-15, under 1e-6 for n < 6e8 corners;
    the coordinates are bounded (< 1e100) so nothing overflows.  Any corner
    not trusted (nearly straight or flat, turning the wrong way, a null side)
    makes its vertex doubtful: its angles are summed with arctan2 as before.
    """
    n_v, n_p = vertex_xy.shape[0], corners.shape[0]
    wraps = np.zeros(n_v, dtype=np.int64)
    doubtful = np.zeros(n_v, dtype=bool)
    reach = sum(_extents(vertex_xy)) if n_v else 0.0
    if not reach < 1e100 or 4 * n_p >= 6e8:
        doubtful[:] = True
        return wraps, doubtful
    least = 1e-15 * reach * reach + 1e-300            # a trusted turn exceeds this
    tri = geometry.triangle
    every_tri, no_tri = geometry.all_triangles, not tri.any()

    lows: dict[int, np.ndarray] = {}

    def lower(k):               # side k points into [pi, 2 pi)
        if k not in lows:
            dx, dy = geometry.side(k)
            lows[k] = (dy < 0) | ((dy == 0) & (dx < 0))
        return lows[k]

    def corner(k, s_in, out, low_out, skip=None):
        in_x, in_y = geometry.side(s_in)
        out_x, out_y = out
        turn = in_x * out_y
        turn -= in_y * out_x
        trusted = turn > least
        del turn
        if skip is not None:
            trusted |= skip
        doubtful[corners[~trusted, k]] = True
        wrap = lower(s_in) & low_out
        wrap &= trusted
        if skip is not None:
            wrap &= ~skip
        wraps[:] += np.bincount(corners[wrap, k], minlength=n_v)

    corner(0, 3, geometry.side(0), lower(0))
    corner(1, 0, geometry.side(1), lower(1))
    # A triangle's apex is corner 2 (N4 = N3): its out side is N3 -> N1.
    if every_tri:
        corner(2, 1, geometry.side(3), lower(3))
    elif no_tri:
        corner(2, 1, geometry.side(2), lower(2))
    else:
        s2, s3 = geometry.side(2), geometry.side(3)
        corner(2, 1, (np.where(tri, s3[0], s2[0]), np.where(tri, s3[1], s2[1])),
               np.where(tri, lower(3), lower(2)))
    if not every_tri:           # a triangle's second copy of its apex has no angle
        corner(3, 2, geometry.side(3), lower(3), skip=tri if not no_tri else None)
    return wraps, doubtful


def _side_lines(pxy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inward unit normals (P, 4, 2) and offsets (P, 4) of the sides of patches.

    For counter-clockwise patches (P, 4, 2) the signed distance of a point x
    from side k is ``normal[k] @ x - offset[k]``, positive inside.  The
    collapsed top side of a triangle gets normal 0 and offset -inf (distance
    +inf: no constraint).
    """
    d = np.roll(pxy, -1, axis=1) - pxy
    length = np.hypot(d[..., 0], d[..., 1])
    real = length > 0
    normal = np.stack([-d[..., 1], d[..., 0]], axis=-1) / np.where(real, length, 1)[..., None]
    offset = np.where(real, (normal * pxy).sum(axis=-1), -np.inf)
    return normal, offset


def _side_distances(normal: np.ndarray, offset: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Signed distances (K, 4) of points (K, 2) from the sides given by
    :func:`_side_lines` rows (K, 4, 2), (K, 4); positive inside."""
    return normal[..., 0] * points[:, None, 0] + normal[..., 1] * points[:, None, 1] - offset


def _grid(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, float, int]:
    """(origin, cell size, cells per column) of a grid for boxes lo, hi (K, 2).

    The cell is half the median box size (a box then covers a few cells and a
    cell meets few boxes) unless the boxes would then cover more than 4 K
    cells in all (a few long edges): then the smallest size for which they
    cover 4 K.  At most 2^30 cells a side, so that cell keys fit int64.
    """
    # Column by column: numpy's reductions over an axis of length 2 crawl.
    origin = np.array([lo[:, 0].min(), lo[:, 1].min()])
    spread = float(np.maximum(hi[:, 0].max() - origin[0], hi[:, 1].max() - origin[1]))
    if not spread > 0:
        return origin, 1.0, 2
    extent = (hi - lo) / spread           # in units of the spread: no under/overflow
    k = lo.shape[0]
    size = max(0.5 * float(np.median(np.maximum(extent[:, 0], extent[:, 1]))), 2.0**-30)
    area = float((extent[:, 0] * extent[:, 1]).sum())
    perimeter = float(extent.sum())
    del extent
    if area / size**2 + perimeter / size > 3 * k:
        # area / c^2 + perimeter / c + k = 4 k
        size = (perimeter + np.sqrt(perimeter**2 + 12 * k * area)) / (6 * k)
    # A subnormal spread would round the cell to zero.
    size = max(size * spread, float(np.finfo(float).smallest_subnormal))
    rows = int((hi[:, 1].max() - origin[1]) // size) + 2
    return origin, size, rows


def _box_cells(lo, hi, origin, size, rows) -> tuple[np.ndarray, np.ndarray]:
    """(cell key, box index) of every grid cell each box lo, hi (K, 2) overlaps."""
    c0 = ((lo - origin) // size).astype(np.int64)
    span = ((hi - origin) // size).astype(np.int64) - c0 + 1
    n = span[:, 0] * span[:, 1]
    box = np.repeat(np.arange(lo.shape[0]), n)
    local = np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)
    cx = c0[box, 0] + local % span[box, 0]
    cy = c0[box, 1] + local // span[box, 0]
    return cx * rows + cy, box


def _box_pairs(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs i < j (unique) of boxes lo, hi (K, 2) sharing a grid cell."""
    if lo.shape[0] < 2:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    key, box = _box_cells(lo, hi, *_grid(lo, hi))
    order = np.lexsort((box, key))
    key, box = key[order], box[order]
    # each entry pairs with the later entries of its cell
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    ends = np.r_[starts[1:], key.size]
    end = np.repeat(ends, ends - starts)
    later = end - np.arange(key.size) - 1
    pos = np.repeat(np.arange(key.size), later)
    step = np.arange(int(later.sum())) - np.repeat(np.cumsum(later) - later, later) + 1
    i, j = box[pos], box[pos + step]
    pair = np.sort(i * lo.shape[0] + j)          # sort + diff: np.unique would hash
    pair = pair[np.r_[True, pair[1:] != pair[:-1]]] if pair.size else pair
    return pair // lo.shape[0], pair % lo.shape[0]


def _points_in_boxes(points, lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """(point, box) index pairs where the point's grid cell meets the box.

    A superset of the pairs with the point inside the box; points (Q, 2),
    boxes lo, hi (K, 2).
    """
    grid = _grid(lo, hi)
    origin, size, rows = grid
    # Sort the (few) points' cells and look every box cell up among them: the
    # boxes are many (every patch), sorting their cells would dominate.
    cell = ((points - origin) // size).astype(np.int64)
    qkey = cell[:, 0] * rows + cell[:, 1]
    order = np.argsort(qkey, kind="stable")
    qkey = qkey[order]
    # Only the boxes near a point can meet one's cell; the rest never make cells.
    near = _boxes_near(qkey, lo, hi, grid)
    key, box = _box_cells(lo[near], hi[near], *grid)
    box = near[box]
    left = np.searchsorted(qkey, key, side="left")
    n = np.searchsorted(qkey, key, side="right") - left
    hit = np.flatnonzero(n)
    left, n, box = left[hit], n[hit], box[hit]
    local = np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)
    point, box = order[np.repeat(left, n) + local], np.repeat(box, n)
    by_point = np.lexsort((box, point))          # point-major: reports stay stable
    return point[by_point], box[by_point]


def _boxes_near(qkey: np.ndarray, lo: np.ndarray, hi: np.ndarray, grid) -> np.ndarray:
    """Indices of the boxes lo, hi (K, 2) that may hold a cell with a key in ``qkey``.

    A superset of the boxes :func:`_box_cells` gives such a cell, found without
    making any box's cells: points are counted on a coarse grid (cells of
    ``F >= 4`` grid cells a side), and a summed-area table tells how many lie
    in the coarse cells under each box, widened by one coarse cell on every
    side.  The widening covers the rounding: a box's first grid cell
    ``(lo - origin) // size`` is within one cell of the exact quotient, a
    quarter coarse cell, and the coarse estimate ``(lo - origin) / (size F)``
    errs by far less than the rest (cells number at most 2^30 a side).
    """
    origin, size, rows = grid
    if not 1e-290 < size < 1e280:       # far from the rounding assumed above
        return np.arange(lo.shape[0])
    # The cell a key names: keys alias past the top row, as _box_cells' do.
    qx, qy = np.divmod(qkey, rows)
    columns = float(hi[:, 0].max() - origin[0]) / size + 2
    shift = 2
    while (columns / 2**shift + 3) * (rows / 2**shift + 3) > 1 << 18:
        shift += 1
    nx, ny = int(columns) // 2**shift + 3, rows // 2**shift + 3
    # Clipping into the coarse grid keeps a point inside every box range
    # that held it (clip is monotone), so the test stays a superset.
    count = np.bincount(np.clip(qx >> shift, 0, nx - 1) * ny + np.clip(qy >> shift, 0, ny - 1),
                        minlength=nx * ny).reshape(nx, ny)
    table = np.zeros((nx + 1, ny + 1), dtype=np.int64)
    np.cumsum(np.cumsum(count, axis=0), axis=1, out=table[1:, 1:])
    scale = 1.0 / (size * 2**shift)

    def coarse(v, axis, widen, bottom, top):
        c = v[:, axis] - origin[axis]             # >= 0: truncation is floor
        c *= scale
        c = c.astype(np.int32)                    # at most 2^30 / F
        c += widen
        np.clip(c, bottom, top, out=c)
        return c

    x0, x1 = coarse(lo, 0, -1, 0, nx - 1), coarse(hi, 0, 2, 1, nx)
    y0, y1 = coarse(lo, 1, -1, 0, ny - 1), coarse(hi, 1, 2, 1, ny)
    # points in coarse cells [x0, x1) x [y0, y1), from the flat table
    x0 *= ny + 1
    x1 *= ny + 1
    flat = table.ravel()
    inside = flat[x1 + y1]
    inside -= flat[x0 + y1]
    inside -= flat[x1 + y0]
    inside += flat[x0 + y0]
    return np.flatnonzero(inside)
