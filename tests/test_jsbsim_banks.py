"""Shortcuts of the JSBSim evaluator that must not change a number: table banks
(engine/jsbsim/lookup.Bank) and the reduced system's one airspeed (JSBSimBuildup.loads).

A bank interpolates the tables that share breakpoints and keys together; each table's value must
be, bit for bit, what the table alone gives (its own cell search and interpolation, and its own
end-slope continuation beyond a clamped key).  When every row has the same airspeed, loads
evaluate what reads only V once; the rows must equal the same rows evaluated in a batch whose
airspeeds differ (where the shortcut is not taken).
"""
from __future__ import annotations

import numpy as np

from aeset.engine import FlightCondition, load_aircraft
from aeset.engine.jsbsim.functions import Env


def _model():
    return load_aircraft("jsbsim:f16").model


def _random_states(rng, n):
    """alpha, beta, p, q, r and the three surfaces (rad, rad/s) of n random points of the f16's data."""
    a, b = rng.uniform(-0.2, 0.75, n), rng.uniform(-0.35, 0.35, n)
    p, q, r = rng.uniform(-0.5, 0.5, (3, n))
    de, da, dr = rng.uniform(-0.45, 0.45, (3, n))
    return a, b, p, q, r, de, da, dr


def test_the_f16s_tables_form_banks():
    m = _model().m
    sizes = sorted(len(b.tables) for b in m.banks)
    # 29 of the f16's tables share breakpoints and keys with another (16 read alpha alone)
    assert sum(sizes) >= 20 and sizes[-1] >= 10
    for b in m.banks:
        assert all(t.bank is b for t in b.tables)
        assert all(all(x is y for x, y in zip(t.breaks, b.tables[0].breaks)) for t in b.tables)


def test_a_bank_gives_each_tables_own_values():
    m = _model().m
    rng = np.random.default_rng(3)
    for bank in m.banks:
        nd = len(bank.breaks)
        # keys inside, on breakpoints and beyond both ends (the clamped keys continue with each
        # table's own end slope where it has one)
        keys = []
        for br in bank.breaks:
            lo, hi = br.lo, br.hi
            w = max(hi - lo, 1.0)
            keys.append(np.concatenate([rng.uniform(lo - 0.3 * w, hi + 0.3 * w, 400), br.bp]))
        n = max(k.size for k in keys)
        keys = [np.resize(k, n) for k in keys]
        env = Env(n, {}, {})
        for t in bank.tables:
            banked = t(*keys, env=env)
            t.bank, alone = None, None
            try:
                alone = t(*keys, env=Env(n, {}, {}))
            finally:
                t.bank = bank
            assert np.array_equal(banked, alone), (nd, t.data.shape)


def test_a_bank_read_again_with_other_keys_in_one_evaluation_reads_them():
    """Two tables of a bank read in one ``Env`` with different key values (a property changed
    between the reads, as a flight-control channel can do): the second gets its own values at
    its keys, not the first read's remembered row."""
    m = _model().m
    bank = max(m.banks, key=lambda b: len(b.tables))
    t0, t1 = bank.tables[0], bank.tables[1]
    rng = np.random.default_rng(8)
    n = 64
    first = [rng.uniform(br.lo, br.hi, n) for br in bank.breaks]
    second = [k[::-1].copy() for k in first]
    env = Env(n, {}, {})
    t0(*first, env=env)
    got = t1(*second, env=env)
    t1.bank = None
    try:
        alone = t1(*second, env=Env(n, {}, {}))
    finally:
        t1.bank = bank
    assert not np.array_equal(t1(*first, env=Env(n, {}, {})), alone)   # the two reads differ
    assert np.array_equal(got, alone)
    # a key array changed in place after the read is a new read too
    first[0][:] = second[0]
    assert np.array_equal(t0(*first, env=env), t0(*first, env=Env(n, {}, {})))


def test_one_airspeed_evaluated_once_gives_the_same_loads():
    bu = _model()
    fc = FlightCondition.from_mach(5000.0, 0.4, "jsbsim")
    rng = np.random.default_rng(11)
    n = 300
    a, b, p, q, r, de, da, dr = _random_states(rng, n)
    V = np.full(n, fc.V)
    one = bu.loads(a, b, p, q, r, V, de, da, dr, None, fc, 0.0)
    # the same rows with one more row at another airspeed: every row evaluated on its own V
    ext = lambda v, extra: np.concatenate([v, [extra]])  # noqa: E731
    mixed = bu.loads(ext(a, 0.1), ext(b, 0.0), ext(p, 0.0), ext(q, 0.0), ext(r, 0.0), ext(V, 0.5 * fc.V),
                     ext(de, 0.0), ext(da, 0.0), ext(dr, 0.0), None, fc, 0.0)
    for x, y in zip(one, mixed):
        assert x.shape == (n,)
        assert np.array_equal(x, y[:n])


def test_a_table_at_one_key_remembers_the_value_of_that_key_only():
    """Single keys (a float, a 0-d or a one-element array: the reduced system's Mach, the
    ground-effect height) are looked up once per table; each key and shape keeps its own value."""
    from aeset.engine.jsbsim.lookup import Table

    rng = np.random.default_rng(5)
    bps = [np.array([0.0, 0.3, 0.6, 1.2]), np.array([-1.0, 0.0, 2.0])]
    data = rng.normal(size=(4, 3))
    t, fresh = Table(bps, data), Table(bps, data)
    for a, b in rng.uniform(-0.5, 2.5, (50, 2)):
        for keys in ((a, b), (np.float64(a), b), (np.array([a]), np.array([b])), (np.array(a), np.array(b))):
            v1, v2 = t(*keys), t(*keys)   # the second from the memo
            # the same keys, twice, through the path of a key per point (no memo)
            ref = fresh(*(np.full(2, float(np.asarray(k).reshape(-1)[0])) for k in keys))[0]
            shape = np.broadcast(*keys).shape
            assert np.array_equal(np.ravel(v1), [ref]) and np.array_equal(np.ravel(v2), [ref])
            assert np.shape(v1) == np.shape(v2) == shape
    assert t(0.1, 0.5) != t(0.2, 0.5)


def test_loads_with_banks_equal_loads_without_them(monkeypatch):
    """The whole model, banks on (the default, batches up to BANK_ROWS) against banks off: the
    same forces and moments bit for bit, with every table's keys differing from row to row."""
    from aeset.engine.jsbsim import lookup

    bu = _model()
    fc = FlightCondition.from_mach(5000.0, 0.4, "jsbsim")
    rng = np.random.default_rng(17)
    n = 250
    a, b, p, q, r, de, da, dr = _random_states(rng, n)
    V = fc.V * rng.uniform(0.6, 1.4, n)   # airspeeds differ: Mach, qbar and the Mach tables per row
    assert n <= lookup.BANK_ROWS and bu.m.banks

    def loads():
        for bank in bu.m.banks:
            for t in bank.tables:
                t.memo = None
        return bu.loads(a, b, p, q, r, V, de, da, dr, None, fc, 0.0)

    banked = loads()
    monkeypatch.setattr(lookup, "BANK_ROWS", 0)
    alone = loads()
    for x, y in zip(banked, alone):
        assert np.all(np.isfinite(x)) and np.array_equal(x, y)


def test_a_remembered_value_cannot_be_changed_by_a_caller():
    from aeset.engine.jsbsim.lookup import Table

    t = Table([np.array([0.0, 1.0])], np.array([0.0, 10.0]))
    v = t(np.array([0.5]))
    with np.testing.assert_raises(ValueError):
        v *= 3.0
    assert t(np.array([0.5]))[0] == 5.0
