"""Python's ``repr`` of many float64 values at once, by numpy integer arithmetic.

The text writers (``.inp``, ``.csv``) print every coordinate as the shortest
decimal that reads back as the same double, which is what ``repr(float)``
prints.  ``repr`` costs about a microsecond a value (David Gay's dtoa, one
Python call each): 10 s of the 5M-quad writes.  :func:`repr_field` computes the
same digits for a whole array with a vectorised form of Ryu's shortest-digit
search (Ulf Adams, "Ryu: fast float-to-string conversion", PLDI 2018) and lays
them out as a character field for :func:`quadmesh.io._join_rows`.

Where Ryu approximates ``x * 10**k`` with precomputed 128-bit powers of five,
this computes it exactly: for ``1e-4 <= |x| < 2**49`` the product of the
55-bit scaled significand and ``5**k`` (``k <= 21``) fits in 128 bits, built
from four 32 x 32-bit products in uint64 arrays.  So the floors of the three
scaled interval points (lower bound, value, upper bound) and whether each is
exact are known exactly, and Ryu's general digit-removal loop (the one that
handles exact ties) gives the shortest, correctly rounded digits.  Values
outside that range (zero excepted), a few per mesh at most, are left to
``repr`` by the caller (the ``done`` mask).  Text layout follows ``repr``: in
that range it is always fixed notation, ``-12.5``, ``0.001``, ``3.0``.
"""

from __future__ import annotations

import numpy as np

#: Fast-path range: fixed notation in repr (1e-4 <= |x| < 1e16), the scaled
#: product below 2**128 and a right shift of 1..63 bits (see the module doc).
_LOW, _HIGH = 1e-4, 2.0 ** 49

_POW5 = np.array([5 ** k for k in range(22)], dtype=np.uint64)
_POW10 = np.array([10 ** k for k in range(20)], dtype=np.uint64)
_MASK32 = np.uint64(0xFFFFFFFF)
_TEN = np.uint64(10)


def shortest_digits(values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Shortest round-trip digits of float64 ``values`` (K,).

    Returns ``digits`` (K,) uint64 and ``exponent`` (K,) int64 with
    ``|value| == digits * 10**exponent`` read back exactly (the digits
    ``repr`` prints, without trailing zeros), and ``done`` (K,) bool: False
    where the value is outside the fast range (then digits/exponent are 0);
    ``0.0`` and ``-0.0`` are done, as digits 0, exponent 0.
    """
    values = np.ascontiguousarray(values, dtype=np.float64)
    magnitude = np.abs(values)
    done = (magnitude >= _LOW) & (magnitude < _HIGH)
    digits = np.zeros(values.shape, dtype=np.uint64)
    exponent = np.zeros(values.shape, dtype=np.int64)
    # usually every value: a slice then, not a gather and two scatters
    at = slice(None) if done.all() else np.flatnonzero(done)
    done |= magnitude == 0
    if not isinstance(at, slice) and not at.size:
        return digits, exponent, done
    x = magnitude[at]
    bits = x.view(np.uint64)
    biased = (bits >> np.uint64(52)).astype(np.int64)          # 1..2046 (normal)
    mantissa = (bits & np.uint64((1 << 52) - 1)) | np.uint64(1 << 52)
    q = biased - 1075                                         # x = mantissa * 2**q
    # Decimal scale: 10**(17 - E) puts 17-19 digits before the point.
    # (log10 may be an ulp off, so E may be one off: 17-19 digits either way;
    # the clip keeps 1e-4 itself in the table should log10 give -4 - ulp.)
    e10 = np.floor(np.log10(x)).astype(np.int64)
    k = np.clip(17 - e10, 3, _POW5.size - 1)                  # 3..21
    shift = -(q - 2 + k)                                      # 1..63 (see _HIGH)
    five = _POW5[k]
    v = mantissa << np.uint64(2)                              # 4m: the value
    hi, lo = _mul_128(v, five)
    even = (mantissa & np.uint64(1)) == 0                     # bounds read as x
    # lower bound 4m - 2 (4m - 1 just above a power of two: half the gap below)
    below = np.where(mantissa == np.uint64(1 << 52), np.uint64(1), np.uint64(2))
    m_hi, m_lo = _sub_128(hi, lo, five * below)
    p_hi, p_lo = _add_128(hi, lo, five * np.uint64(2))
    vr, vr_exact = _shift_128(hi, lo, shift)
    vm, vm_exact = _shift_128(m_hi, m_lo, shift)
    vp, vp_exact = _shift_128(p_hi, p_lo, shift)
    # The range guarantees these; checked anyway, as it costs little.
    fits = (shift >= 1) & (shift <= 63) & (p_hi >> shift.astype(np.uint64) == 0)
    if not fits.all():                                    # pragma: no cover
        at = np.arange(values.size)[at]
        done[at[~fits]] = False
        at, k, even = at[fits], k[fits], even[fits]
        vr, vm, vp = vr[fits], vm[fits], vp[fits]
        vr_exact, vm_exact, vp_exact = vr_exact[fits], vm_exact[fits], vp_exact[fits]
    vp -= (vp_exact & ~even).astype(np.uint64)                # exclusive upper bound
    out, removed = _remove_digits(vr, vm, vp, vr_exact, vm_exact & even, even)
    # Strip trailing zeros (not expected from the search, but repr never prints them).
    tens = np.flatnonzero(out % _TEN == 0)
    while tens.size:
        out[tens] //= _TEN
        removed[tens] += 1
        tens = tens[out[tens] % _TEN == 0]
    digits[at] = out
    exponent[at] = removed - k
    return digits, exponent, done


def repr_field(values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``repr`` texts of float64 ``values`` (K,) as a character field.

    Returns ``chars`` (K, W) uint8, ``keep`` (K, W) bool (the characters of
    each text, in order, are ``chars[i][keep[i]]``) and ``done`` (K,) bool;
    rows not done hold no text and must be filled by the caller (``repr``).
    Best called on chunks of some 10**5 values (the temporaries stay small).
    """
    digits, exponent, done = shortest_digits(values)
    k = values.shape[0]
    # fixed notation: integer part, '.', a fraction of f >= 1 digits.  digits
    # < 10**18 < 10**19, so a fraction of 19 or more digits has no integer part.
    frac_digits = np.maximum(-exponent, 1)
    p = _POW10[np.clip(-exponent, 0, _POW10.size - 1)]
    whole = digits // p
    frac = digits - whole * p
    int_part = whole * _POW10[np.maximum(exponent, 0)]        # exponent > 0: 120.0
    int_chars = _digit_columns(int_part)
    int_keep = np.logical_or.accumulate(int_chars != ord("0"), axis=1)
    int_keep[:, -1] = True                                    # 0 is written "0"
    frac_chars = _digit_columns(frac, int(frac_digits.max()) if k else 1)
    width_f = frac_chars.shape[1]
    chars = np.empty((k, 2 + int_chars.shape[1] + width_f), dtype=np.uint8)
    keep = np.empty(chars.shape, dtype=bool)
    chars[:, 0] = ord("-")
    keep[:, 0] = np.signbit(values)
    dot = 1 + int_chars.shape[1]
    chars[:, 1:dot], keep[:, 1:dot] = int_chars, int_keep
    chars[:, dot] = ord(".")
    keep[:, dot] = True
    chars[:, dot + 1:] = frac_chars
    np.greater_equal(np.arange(width_f), (width_f - frac_digits)[:, None],
                     out=keep[:, dot + 1:])
    keep[~done] = False
    return chars, keep, done


#: "0000" .. "9999" as little-endian uint32 words (4 ASCII digits each).
_FOUR_DIGITS = np.frombuffer("".join(f"{i:04d}" for i in range(10000)).encode(),
                             dtype="<u4").copy()
_TEN_THOUSAND = np.uint64(10000)


def _digit_columns(values: np.ndarray, width: int | None = None) -> np.ndarray:
    """Decimal digits of uint64 ``values`` (K,), zero-padded and right-aligned
    in (K, W) uint8, ``W = width`` or as many as the largest value needs."""
    if width is None:
        width = len(str(int(values.max()))) if values.size else 1
    words = -(-width // 4)
    out = np.empty((values.shape[0], words), dtype="<u4")
    rest = values
    for word in range(words - 1, -1, -1):                     # 4 digits at a time
        quotient = rest // _TEN_THOUSAND
        out[:, word] = _FOUR_DIGITS[rest - quotient * _TEN_THOUSAND]
        rest = quotient
    return out.view(np.uint8)[:, 4 * words - width:]


def _remove_digits(vr, vm, vp, vr_zeros, vm_zeros, accept_bounds):
    """Ryu's general digit removal (d2s.c step 4) on arrays; the shortest
    digits and the count removed.  ``vm_zeros`` is False where the lower bound
    is not accepted (odd mantissa).  Whole-array steps while many values
    still lose digits, then steps on the remaining few."""
    removed = np.zeros(vr.shape, dtype=np.int64)
    last = np.zeros(vr.shape, dtype=np.uint64)
    while True:                            # at most ~19 rounds
        vp_10 = vp // _TEN
        vm_10 = vm // _TEN
        go = vp_10 > vm_10
        count = int(np.count_nonzero(go))
        if 4 * count < go.size:
            break
        vr_10 = vr // _TEN
        vm_zeros &= (vm == vm_10 * _TEN) | ~go
        vr_zeros &= (last == 0) | ~go
        np.copyto(last, vr - vr_10 * _TEN, where=go)
        np.copyto(vr, vr_10, where=go)
        np.copyto(vp, vp_10, where=go)
        np.copyto(vm, vm_10, where=go)
        removed += go
    active = np.flatnonzero(go)
    while active.size:
        vm_10 = vm[active] // _TEN
        vm_zeros[active] &= vm[active] - vm_10 * _TEN == 0
        vr_zeros[active] &= last[active] == 0
        vr_10 = vr[active] // _TEN
        last[active] = vr[active] - vr_10 * _TEN
        vr[active], vp[active], vm[active] = vr_10, vp[active] // _TEN, vm_10
        removed[active] += 1
        active = active[vp[active] // _TEN > vm[active] // _TEN]
    # an accepted, exact lower bound: drop its trailing zeros too
    active = np.flatnonzero(vm_zeros)
    while active.size:
        vm_10 = vm[active] // _TEN
        go = vm[active] - vm_10 * _TEN == 0
        active, vm_10 = active[go], vm_10[go]
        if not active.size:
            break
        vr_zeros[active] &= last[active] == 0
        vr_10 = vr[active] // _TEN
        last[active] = vr[active] - vr_10 * _TEN
        vr[active], vp[active] = vr_10, vp[active] // _TEN
        vm[active] = vm_10
        removed[active] += 1
    # exactly ...50000: round half to even
    tie = vr_zeros & (last == 5) & (vr % np.uint64(2) == 0)
    last[tie] = 4
    up = ((vr == vm) & (~accept_bounds | ~vm_zeros)) | (last >= 5)
    return vr + up.astype(np.uint64), removed


def _mul_128(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact a * b as (high, low) uint64 words, for a < 2**56 and b < 2**50."""
    a_hi, a_lo = a >> np.uint64(32), a & _MASK32
    b_hi, b_lo = b >> np.uint64(32), b & _MASK32
    low = a_lo * b_lo
    mid = a_lo * b_hi + a_hi * b_lo + (low >> np.uint64(32))     # < 2**57: no overflow
    return a_hi * b_hi + (mid >> np.uint64(32)), (low & _MASK32) | (mid << np.uint64(32))


def _add_128(hi, lo, b):
    low = lo + b
    return hi + (low < lo).astype(np.uint64), low


def _sub_128(hi, lo, b):
    low = lo - b
    return hi - (low > lo).astype(np.uint64), low


def _shift_128(hi, lo, shift):
    """floor((hi, lo) / 2**shift) as uint64 (it fits) and whether it is exact,
    for shifts 1..63."""
    s = shift.astype(np.uint64)
    floor = (lo >> s) | (hi << (np.uint64(64) - s))
    exact = (lo & ((np.uint64(1) << s) - np.uint64(1))) == 0
    return floor, exact
