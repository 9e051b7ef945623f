"""Sequences and material choice of the synthpipe sampler, in pure Python.

No bpy here: this module is imported by the add-on (addon/preview.py) and by
tests running outside Blender.  Everything is bit-exact with the C library:

* ``sobol_u32``: Joe-Kuo Sobol points in Gray-code order, as 32-bit fixed point
  (native/src/dataset/sequence.c; ``scipy.stats.qmc.Sobol(d, scramble=False, bits=32)``
  gives the same integers, and the default ``bits=30`` engine gives ``u / 4``).
  scipy is used when it can be imported (Debian's Blender has it; the official
  Blender builds ship numpy only); otherwise, and for start indices beyond
  2^20 (scipy's ``fast_forward`` steps through every skipped point), the points
  come from the Joe-Kuo direction numbers of the first 64 dimensions embedded
  below (the preview needs one dimension per dummy slot name).
* ``owen_u32``: Burley's hash-based Owen scrambling with the per-dimension
  seeds of docs/sequences.md (``sp__owen_scramble_u32``, ``dimension_seed``).
* ``random_u32``: the counter-based "random" sequence.
* ``choose_index`` / ``choose_weighted``: ``sp__choose_index`` and
  ``sp__choose_weighted`` (native/src/dataset/distribution.c) on the double
  ``u = u32 / 2^32``.
* ``slot_rotation`` / ``rotate_u32``: the Cranley-Patterson shift of a
  ``<material slot="*">`` rule (native/src/dataset/sampler.c ``slot_rotation``).
* ``Material``, ``Slot``, ``material_fits_slot``, ``slot_candidates``: the
  compatibility rule of docs/format-database.md, candidates in material-id
  byte order (``sp_database_slot_candidates``).

Coordinates are integers ``u`` in ``0 .. 2^32 - 1`` (value ``u / 2^32``).
"""

import math
import warnings

MASK32 = 0xFFFFFFFF
MASK64 = 0xFFFFFFFFFFFFFFFF
TWO32 = 4294967296.0
MAX_INDEX = 1 << 32  # indices 0 .. 2^32 - 1
SOBOL_MAX_DIMS = 21201

SEQUENCE_KINDS = ("sobol", "sobol-owen", "random")

# Pools as a bit mask (SP_POOL_TRAIN / VAL / TEST); an empty set means all.
POOL_BITS = {"train": 1, "val": 2, "test": 4}
POOL_ALL = 7


# --- hashing -----------------------------------------------------------------

def hash64(x):
    """sp__hash64: the output function of splitmix64 (Stafford's Mix13)."""
    x &= MASK64
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & MASK64
    return x ^ (x >> 31)


def reverse_bits32(x):
    x &= MASK32
    x = ((x >> 1) & 0x55555555) | ((x & 0x55555555) << 1)
    x = ((x >> 2) & 0x33333333) | ((x & 0x33333333) << 2)
    x = ((x >> 4) & 0x0F0F0F0F) | ((x & 0x0F0F0F0F) << 4)
    x = ((x >> 8) & 0x00FF00FF) | ((x & 0x00FF00FF) << 8)
    return ((x >> 16) | (x << 16)) & MASK32


def owen_scramble_u32(value, seed):
    """sp__owen_scramble_u32: Burley's nested scramble with the LK-style hash."""
    seed &= MASK32
    x = reverse_bits32(value)
    x ^= (x * 0x3D20ADEA) & MASK32
    x = (x + seed) & MASK32
    x = (x * ((seed >> 16) | 1)) & MASK32
    x ^= (x * 0x05526C56) & MASK32
    x ^= (x * 0x53A22864) & MASK32
    return reverse_bits32(x)


def seed_u64(seed):
    """A seed as the C library's uint64_t (negative Python ints wrap)."""
    return int(seed) & MASK64


def dimension_seed(seed, dim):
    """The Owen seed of dimension ``dim``: (uint32) sp__hash64(seed ^ sp__hash64(dim + 1))."""
    return hash64(seed_u64(seed) ^ hash64(dim + 1)) & MASK32


def fnv1a64(data):
    """FNV-1a, 64 bits, over the UTF-8 bytes of ``data`` (str or bytes)."""
    if isinstance(data, str):
        data = data.encode("utf-8")
    h = 14695981039346656037
    for c in data:
        h ^= c
        h = (h * 1099511628211) & MASK64
    return h


def slot_rotation(name):
    """The per-slot-name shift of a slot="*" rule: top 32 bits of sp__hash64(FNV-1a-64(name))."""
    return hash64(fnv1a64(name)) >> 32


def rotate_u32(u, rotation):
    """((u + rotation) mod 2^32): the rotated coordinate of a slot="*" slot."""
    return (int(u) + int(rotation)) & MASK32


# --- Sobol ---------------------------------------------------------------------

# Joe-Kuo new-joe-kuo-6.21201, dimensions 0..63, as (poly, (m_1 .. m_s)) in
# scipy's convention (scipy/stats/_sobol_direction_numbers.npz: poly with its
# leading and constant terms, s = bit_length(poly) - 1; dimension 0 is van der
# Corput).  Only used when scipy is not importable; tests/blender/test_preview.py
# checks it against scipy.
_JOE_KUO_64 = (
    (1, ()), (3, (1,)), (7, (1, 3)), (11, (1, 3, 1)), (13, (1, 1, 1)), (19, (1, 1, 3, 3)),
    (25, (1, 3, 5, 13)), (37, (1, 1, 5, 5, 17)), (41, (1, 1, 5, 5, 5)), (47, (1, 1, 7, 11, 19)),
    (55, (1, 1, 5, 1, 1)), (59, (1, 1, 1, 3, 11)), (61, (1, 3, 5, 5, 31)),
    (67, (1, 3, 3, 9, 7, 49)), (91, (1, 1, 1, 15, 21, 21)), (97, (1, 3, 1, 13, 27, 49)),
    (103, (1, 1, 1, 15, 7, 5)), (109, (1, 3, 1, 15, 13, 25)), (115, (1, 1, 5, 5, 19, 61)),
    (131, (1, 3, 7, 11, 23, 15, 103)), (137, (1, 3, 7, 13, 13, 15, 69)),
    (143, (1, 1, 3, 13, 7, 35, 63)), (145, (1, 3, 5, 9, 1, 25, 53)),
    (157, (1, 3, 1, 13, 9, 35, 107)), (167, (1, 3, 1, 5, 27, 61, 31)),
    (171, (1, 1, 5, 11, 19, 41, 61)), (185, (1, 3, 5, 3, 3, 13, 69)),
    (191, (1, 1, 7, 13, 1, 19, 1)), (193, (1, 3, 7, 5, 13, 19, 59)),
    (203, (1, 1, 3, 9, 25, 29, 41)), (211, (1, 3, 5, 13, 23, 1, 55)),
    (213, (1, 3, 7, 3, 13, 59, 17)), (229, (1, 3, 1, 3, 5, 53, 69)),
    (239, (1, 1, 5, 5, 23, 33, 13)), (241, (1, 1, 7, 7, 1, 61, 123)),
    (247, (1, 1, 7, 9, 13, 61, 49)), (253, (1, 3, 3, 5, 3, 55, 33)),
    (285, (1, 3, 1, 15, 31, 13, 49, 245)), (299, (1, 3, 5, 15, 31, 59, 63, 97)),
    (301, (1, 3, 1, 11, 11, 11, 77, 249)), (333, (1, 3, 1, 11, 27, 43, 71, 9)),
    (351, (1, 1, 7, 15, 21, 11, 81, 45)), (355, (1, 3, 7, 3, 25, 31, 65, 79)),
    (357, (1, 3, 1, 1, 19, 11, 3, 205)), (361, (1, 1, 5, 9, 19, 21, 29, 157)),
    (369, (1, 3, 7, 11, 1, 33, 89, 185)), (391, (1, 3, 3, 3, 15, 9, 79, 71)),
    (397, (1, 3, 7, 11, 15, 39, 119, 27)), (425, (1, 1, 3, 1, 11, 31, 97, 225)),
    (451, (1, 1, 1, 3, 23, 43, 57, 177)), (463, (1, 3, 7, 7, 17, 17, 37, 71)),
    (487, (1, 3, 1, 5, 27, 63, 123, 213)), (501, (1, 1, 3, 5, 11, 43, 53, 133)),
    (529, (1, 3, 5, 5, 29, 17, 47, 173, 479)), (539, (1, 3, 3, 11, 3, 1, 109, 9, 69)),
    (545, (1, 1, 1, 5, 17, 39, 23, 5, 343)), (557, (1, 3, 1, 5, 25, 15, 31, 103, 499)),
    (563, (1, 1, 1, 11, 11, 17, 63, 105, 183)), (601, (1, 1, 5, 11, 9, 29, 97, 231, 363)),
    (607, (1, 1, 5, 15, 19, 45, 41, 7, 383)), (617, (1, 3, 7, 7, 31, 19, 83, 137, 221)),
    (623, (1, 1, 1, 3, 23, 15, 111, 223, 83)), (631, (1, 1, 5, 13, 31, 15, 55, 25, 161)),
    (637, (1, 1, 3, 13, 25, 47, 39, 87, 257)),
)

_direction_cache = {}
_SCIPY_MAX_SKIP = 1 << 20


def _direction_numbers(dim):
    """v_1 .. v_32 of one dimension (v_j = m_j << (32 - j)), Bratley-Fox recurrence."""
    v = _direction_cache.get(dim)
    if v is not None:
        return v
    poly, minit = _JOE_KUO_64[dim]
    s = poly.bit_length() - 1
    if s == 0:
        m = [1] * 32
    else:
        a = (poly >> 1) & ((1 << (s - 1)) - 1)
        m = list(minit)
        for j in range(s, 32):  # m_(j+1), 0-based m[j]
            x = m[j - s] ^ (m[j - s] << s)
            for k in range(1, s):
                if (a >> (s - 1 - k)) & 1:
                    x ^= m[j - k] << k
            m.append(x)
    v = tuple((m[j] << (31 - j)) & MASK32 for j in range(32))
    _direction_cache[dim] = v
    return v


def _check_range(index, count, dims):
    if dims < 1:
        raise ValueError("a sequence needs at least one dimension")
    if index < 0 or count < 0 or index + count > MAX_INDEX:
        raise ValueError("sample indices must lie in 0 .. 2^32 - 1")


def _sobol_pure(index, count, dims):
    if dims > len(_JOE_KUO_64):
        raise ValueError(
            "%d dimensions: without scipy, at most %d are available" % (dims, len(_JOE_KUO_64)))
    vs = [_direction_numbers(d) for d in range(dims)]
    rows = []
    for i in range(index, index + count):
        g = i ^ (i >> 1)
        row = [0] * dims
        j = 0
        while g:
            if g & 1:
                for d in range(dims):
                    row[d] ^= vs[d][j]
            g >>= 1
            j += 1
        rows.append(row)
    return rows


def _sobol_scipy(index, count, dims):
    from scipy.stats import qmc  # noqa: lazily, scipy is optional
    try:
        eng = qmc.Sobol(dims, scramble=False, bits=32)
        factor = 1
    except TypeError:  # scipy < 1.9 has no bits argument: 30 bits, u = 4k
        if index + count > (1 << 30):
            raise
        eng = qmc.Sobol(dims, scramble=False)
        factor = 4
    if index:
        eng.fast_forward(index)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "balance properties" of non-2^k counts
        pts = eng.random(count)
    # values are k / 2^bits exactly; back to integers
    scale = TWO32 / factor
    return [[int(round(x * scale)) * factor for x in row] for row in pts.tolist()]


def have_scipy():
    try:
        from scipy.stats import qmc  # noqa: F401
    except Exception:
        return False
    return True


def sobol_u32(index, count, dims, use_scipy=None):
    """Points ``index .. index + count - 1`` of the ``dims``-dimensional Sobol
    sequence, as lists of 32-bit fixed-point coordinates."""
    _check_range(index, count, dims)
    if dims > SOBOL_MAX_DIMS:
        raise ValueError("at most %d Sobol dimensions" % SOBOL_MAX_DIMS)
    if count == 0:
        return []
    if use_scipy is None:
        # scipy's fast_forward steps through the skipped points one by one: far
        # into the sequence the direct (popcount) computation is much faster
        use_scipy = have_scipy() and (index < _SCIPY_MAX_SKIP or dims > len(_JOE_KUO_64))
    if use_scipy:
        return _sobol_scipy(index, count, dims)
    return _sobol_pure(index, count, dims)


def owen_u32(index, count, dims, seed, use_scipy=None):
    """The same points, Owen-scrambled with ``seed`` (sequence="sobol-owen")."""
    seeds = [dimension_seed(seed, d) for d in range(dims)]
    return [[owen_scramble_u32(x, seeds[d]) for d, x in enumerate(row)]
            for row in sobol_u32(index, count, dims, use_scipy)]


def random_u32(index, count, dims, seed):
    """The counter-based sequence="random": high 32 bits of sp__hash64(seed ^ sp__hash64((i << 32) | d))."""
    _check_range(index, count, dims)
    s = seed_u64(seed)
    return [[hash64(s ^ hash64((i << 32) | d)) >> 32 for d in range(dims)]
            for i in range(index, index + count)]


def points_u32(kind, index, count, dims, seed=0, use_scipy=None):
    """Points of a scenario's sequence kind ("sobol", "sobol-owen", "random")."""
    if kind == "sobol":
        return sobol_u32(index, count, dims, use_scipy)
    if kind == "sobol-owen":
        return owen_u32(index, count, dims, seed, use_scipy)
    if kind == "random":
        return random_u32(index, count, dims, seed)
    raise ValueError("unknown sequence kind %r" % (kind,))


def to_unit(u):
    """u / 2^32 as the exact double the C library uses."""
    return u / TWO32


# --- choices -----------------------------------------------------------------

_UNIT_MAX = 1.0 - 2.0 ** -53


def _clamp_unit(u):
    if u != u:  # NaN
        return 0.0
    return min(max(u, 0.0), _UNIT_MAX)


def choose_index(u, n):
    """sp__choose_index: min(floor(u * n), n - 1) for the double u in [0, 1)."""
    if n <= 0:
        return 0
    x = math.floor(_clamp_unit(u) * float(n))
    return n - 1 if x >= n else int(x)


def choose_weighted(u, cdf):
    """sp__choose_weighted: the first i with u < cdf[i] (n - 1 when none)."""
    n = len(cdf)
    if n == 0:
        return 0
    u = _clamp_unit(u)
    lo, hi = 0, n
    while lo < hi:
        mid = lo + (hi - lo) // 2
        if u < cdf[mid]:
            hi = mid
        else:
            lo = mid + 1
    return lo if lo < n else n - 1


def build_cdf(weights):
    """The sampler's cdf of candidate weights (native/src/dataset/sampler.c build_cdf):
    None when every weight is equal (plain choice), exact 1 from the last
    positive weight on.  Raises ValueError when the weights sum to zero."""
    w = [float(x) for x in weights]
    total = 0.0
    for x in w:
        total += x
    if not total > 0:
        raise ValueError("the weights of all candidates are zero")
    if all(x == w[0] for x in w):
        return None
    cdf, acc = [], 0.0
    for x in w:
        acc += x
        cdf.append(acc / total)
    last = len(w) - 1
    while last > 0 and w[last] == 0:
        last -= 1
    for i in range(last, len(w)):
        cdf[i] = 1.0
    return cdf


def material_weight(weights, mat):
    """The weight of a material candidate under a rule's ``<weight>`` list
    [(key, name, value)], key "id" or "tag": the most specific match (id over
    tag, the first among equals), else 1 (sampler.c item_weight)."""
    best, rank = None, 0
    for key, name, value in weights:
        r = 0
        if key == "id" and name == mat.id:
            r = 2
        elif key == "tag" and name in mat.tags:
            r = 1
        if r > rank:
            rank, best = r, value
    return 1.0 if best is None else float(best)


def choose(u, n, cdf=None):
    """The sampler's choice among n candidates (sampler.c choose())."""
    return choose_weighted(u, cdf) if cdf is not None else choose_index(u, n)


# --- the compatibility rule -------------------------------------------------------

def id_key(s):
    """Byte-wise (strcmp) order of ids."""
    return s.encode("utf-8")


def _tokens(items):
    return tuple(sorted({t for t in items if t}, key=id_key))


def pool_mask(pools):
    """A set/list of "train"/"val"/"test" (any case) as a bit mask; empty means all."""
    m = 0
    for p in pools or ():
        m |= POOL_BITS.get(str(p).lower(), 0)
    return m or POOL_ALL


class Material:
    """A database material as far as the compatibility rule goes."""

    __slots__ = ("id", "universal", "targeted", "tags", "targets", "pools", "name", "ref")

    def __init__(self, id, universal=False, targeted=False, tags=(), targets=(),
                 pools=POOL_ALL, name=None, ref=None):
        self.id = id
        self.universal = bool(universal)
        self.targeted = bool(targeted)
        self.tags = _tokens(tags)
        self.targets = _tokens(targets)
        self.pools = pools if isinstance(pools, int) else pool_mask(pools)
        self.name = name if name is not None else id
        self.ref = ref  # the caller's object (the Blender material in the add-on)

    @property
    def kind(self):
        if self.universal and self.targeted:
            return "both"
        if self.universal:
            return "universal"
        if self.targeted:
            return "targeted"
        return "fixed"

    def __repr__(self):
        return "Material(%r, %s)" % (self.id, self.kind)


class Slot:
    """A model slot: kind "tags" (tags), "target" (target) or "fixed" (material id)."""

    __slots__ = ("name", "kind", "tags", "target", "material")

    def __init__(self, name, kind, tags=(), target=None, material=None):
        if kind not in ("tags", "target", "fixed"):
            raise ValueError("slot kind must be tags, target or fixed")
        self.name = name
        self.kind = kind
        self.tags = _tokens(tags)
        self.target = target
        self.material = material

    @property
    def dummy(self):
        return self.kind != "fixed"

    def __repr__(self):
        what = {"tags": " ".join(self.tags), "target": self.target,
                "fixed": self.material}[self.kind]
        return "Slot(%r, %s=%r)" % (self.name, self.kind, what)


def material_fits_slot(mat, slot):
    """sp_material_fits_slot: tags slot <- universal sharing a tag; target slot
    <- targeted listing the target; fixed slot <- only its named material."""
    if slot.kind == "tags":
        return mat.universal and bool(set(mat.tags) & set(slot.tags))
    if slot.kind == "target":
        return mat.targeted and slot.target in mat.targets
    return mat.id == slot.material


def slot_candidates(materials, slot, pools=POOL_ALL):
    """The candidates of a slot among ``materials`` whose pools intersect
    ``pools``, in id (byte) order; a fixed slot has its one material whatever
    the pools (sp_database_slot_candidates)."""
    ordered = sorted(materials, key=lambda m: id_key(m.id))
    if slot.kind == "fixed":
        return [m for m in ordered if m.id == slot.material][:1]
    return [m for m in ordered if (m.pools & pools) and material_fits_slot(m, slot)]


def choose_material(candidates, u, catch_all_name=None, cdf=None):
    """The candidate a dummy slot gets for the 32-bit coordinate ``u`` of its
    rule.  ``catch_all_name``: the slot's name when its rule is slot="*" (the
    coordinate is then rotated by slot_rotation(name)).  Returns
    (position, candidate, u_used) or (None, None, u_used) without candidates."""
    if catch_all_name is not None:
        u = rotate_u32(u, slot_rotation(catch_all_name))
    if not candidates:
        return None, None, u
    pos = choose(to_unit(u), len(candidates), cdf)
    return pos, candidates[pos], u


# --- the preview's sample plan ------------------------------------------------------

def preview_dimensions(models):
    """The coordinates of the randomizer check: the distinct names of the
    dummy slots of ``models`` (iterables of Slot), sorted byte-wise; slot name
    k is coordinate k."""
    names = {s.name for slots in models for s in slots if s.dummy}
    return sorted(names, key=id_key)


def preview_indices(page, count):
    """Sample indices of one page: page * count + k, k = 0 .. count - 1."""
    page, count = int(page), int(count)
    if page < 0 or count < 1:
        raise ValueError("page must be >= 0 and count >= 1")
    first = page * count
    if first + count > MAX_INDEX:
        raise ValueError("page %d is beyond the 2^32 samples of the sequence" % page)
    return list(range(first, first + count))


def preview_plan(models, materials, seed, page, count, pools=POOL_ALL, use_scipy=None):
    """The material of every dummy slot of every model for the variants of one page.

    models: {model key: [Slot, ...]} (slot i = material slot i).
    Returns (names, rows): names = preview_dimensions(), rows = one dict per
    variant k: {"index": sample index, "u": [u32 per coordinate],
    "choices": {model key: [(slot, position, Material or None), ...]}},
    fixed slots with position None and their material (or None when it is not
    among ``materials``).
    """
    names = preview_dimensions(models.values())
    coord = {n: d for d, n in enumerate(names)}
    indices = preview_indices(page, count)
    if names:
        pts = owen_u32(indices[0], len(indices), len(names), seed, use_scipy)
    else:
        pts = [[] for _ in indices]
    cands = {}
    for key, slots in models.items():
        cands[key] = [slot_candidates(materials, s, pools) for s in slots]
    rows = []
    for i, pt in zip(indices, pts):
        choices = {}
        for key, slots in models.items():
            lst = []
            for s, cand in zip(slots, cands[key]):
                if not s.dummy:
                    lst.append((s, None, cand[0] if cand else None))
                    continue
                pos, mat, _ = choose_material(cand, pt[coord[s.name]])
                lst.append((s, pos, mat))
            choices[key] = lst
        rows.append({"index": i, "u": list(pt), "choices": choices})
    return names, rows


def random_rule_xml(mode, value=0.5, coord=None, indent="    "):
    """The <random> rule of an <object> for the randomizer check's Object Info Random setting
    (properties.preview_random): "" for 'HASH' (no rule: the hash of the sample and the
    object), a uniform coordinate for 'UNIFORM', a fixed value (in [0, 1)) for 'FIXED'.
    ``coord``: the coordinate it binds (None: the lowest free one), after every coordinate
    of the material rules and the model so that it moves none of them."""
    if mode in (None, "", "HASH"):
        return ""
    at = "" if coord is None else ' coord="%d"' % coord
    if mode == "UNIFORM":
        return '%s<random%s><uniform min="0" max="1"/></random>\n' % (indent, at)
    if mode == "FIXED":
        v = float(value)
        if not (0.0 <= v < 1.0):
            raise ValueError("Object Info Random: a fixed value must be in [0, 1), not %r" % value)
        return '%s<random%s><fixed value="%.9g"/></random>\n' % (indent, at, v)
    raise ValueError("Object Info Random: unknown mode %r" % (mode,))


def preview_scenario_xml(model_ids, slot_names, seed, samples, name="preview", random=None):
    """A scenario that ``synthpipe sample`` resolves to the same materials as
    the preview: one object whose candidate models are ``model_ids``, one
    ``<material slot>`` rule per name of ``slot_names`` (preview_dimensions()
    order, so rule k binds coordinate k), the model selection on the
    coordinate after them, sequence sobol-owen with the preview seed, and
    restart per model so that sample ``j * samples + i`` shows model j (in id
    order) at point i, the preview's variant i.  ``random``: (mode, value) of the Object
    Info Random setting (random_rule_xml; its coordinate follows the model's)."""
    ids = " ".join(sorted(model_ids, key=id_key))
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<scenario format="1" name="%s">' % name,
        '  <sampling samples="%d" seed="%d" sequence="sobol-owen" restart="object.model"/>'
        % (samples, seed_u64(seed)),
        '  <object name="object">',
        '    <model ids="%s" coord="%d"/>' % (ids, len(slot_names)),
    ]
    for n in slot_names:
        lines.append('    <material slot="%s"/>' % n)
    if random:
        rule = random_rule_xml(random[0], random[1], len(slot_names) + 1)
        if rule:
            lines.append(rule.rstrip("\n"))
    lines += ["  </object>", "</scenario>", ""]
    return "\n".join(lines)
