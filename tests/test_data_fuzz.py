"""Fuzzing the measurement loader (Debian's python3-hypothesis): datasets made from the paper's by dropping,
reordering and renaming columns, replacing cells with any text or number (huge, NaN, inf), inserting blank
lines and cells, re-encoding and changing line ends. Each either loads, and then every observation lies in
its declared range, or raises the project's DataError naming the file (and the row it names exists);
never another exception. `extrudem compare` on the malformed ones exits 2, starts no campaign and writes
nothing into --out."""
import collections
import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from extrudem import cli, experiments
from extrudem.evidence import data, observables

FILES = ("observations.csv", "mixes.csv")
ORIGINAL = {name: (data.BUNDLED / name).read_text() for name in FILES}


def _table(text):
    import csv
    return [row for row in csv.reader(text.splitlines())]


def _text(table):
    import csv
    import io
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(table)
    return buf.getvalue()


CELLS = st.one_of(
    st.text(max_size=12),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(min_value=-10 ** 30, max_value=10 ** 30).map(str),
    st.sampled_from(["", " ", "nan", "NaN", "inf", "-inf", "1e300", "-1e300", "1e-300", "0", "-0", "1,5", "１４０",
                     "mm", "N", "lower", "upper", "M1", "M4", "slump", "clogging", "\t", '"', "x\ny"]),
)


@st.composite
def edits(draw):
    """A list of edits of one table: (kind, arguments)."""
    kinds = st.sampled_from(["drop", "swap", "rename", "cell", "cell", "cell", "blank", "empty_row", "duplicate",
                             "truncate", "extend"])
    return draw(st.lists(st.tuples(kinds, st.integers(0, 40), st.integers(0, 40), CELLS), min_size=1, max_size=4))


def _apply(table, edit_list):
    """The table after the edits; indices wrap around, so every drawn edit applies somewhere."""
    table = [list(r) for r in table]
    for kind, i, j, cell in edit_list:
        r = i % len(table)
        row = table[r]
        c = j % len(row) if row else 0
        if kind == "drop":
            for other in table:
                del other[c:c + 1]
        elif kind == "swap":
            k = i % len(row) if row else 0
            for other in table:
                if len(other) > max(c, k):
                    other[c], other[k] = other[k], other[c]
        elif kind == "rename" and table[0]:
            table[0][j % len(table[0])] = cell
        elif kind == "cell" and row:
            row[c] = cell
        elif kind == "blank":
            table.insert(r, [])
        elif kind == "empty_row":
            table.insert(r, [""] * len(table[0]))
        elif kind == "duplicate":
            table.insert(r, list(row))
        elif kind == "truncate":
            table[r] = row[:c]
        elif kind == "extend":
            table[r] = row + [cell]
    return table


@st.composite
def datasets(draw):
    """{file name: bytes} of a dataset, and whether anything was changed."""
    files, changed = {}, False
    for name in FILES:
        edit_list = draw(st.one_of(st.just([]), edits()))
        text = _text(_apply(_table(ORIGINAL[name]), edit_list)) if edit_list else ORIGINAL[name]
        newline = draw(st.sampled_from(["\n", "\r\n", "\r"]))
        encoding = draw(st.sampled_from(["utf-8", "utf-8", "utf-8", "utf-8-sig", "latin-1", "cp1252", "utf-16"]))
        raw = text.replace("\n", newline).encode(encoding, errors="replace")
        changed |= bool(edit_list) or newline == "\r" or encoding == "utf-16"
        files[name] = raw
    return files, changed


def _write(folder, files):
    folder.mkdir(parents=True, exist_ok=True)
    for name, raw in files.items():
        (folder / name).write_bytes(raw)


def _check_loaded(observations, mixes):
    """What the loader hands over obeys every declared range."""
    for o in observations:
        spec = experiments.OBSERVABLES[o.experiment]
        assert spec.holds(o.value), o
        assert math.isnan(o.uncertainty) or (math.isfinite(o.uncertainty) and o.uncertainty >= 0), o
        if spec.nozzle:
            assert spec.nozzle[0] <= o.nozzle < spec.nozzle[1], o
        else:
            assert math.isnan(o.nozzle), o
        assert math.isnan(o.time) or spec.times[0] <= o.time <= spec.times[1], o
        assert o.mix in mixes and o.provenance, o
    for m in mixes.values():
        for column, (low, high, _) in observables.MIX_RANGES.items():
            assert low < m[column] < high, m


def test_every_generated_dataset_loads_valid_or_is_named(tmp_path_factory):
    stats = collections.Counter()

    @settings(max_examples=1500, derandomize=True, database=None, deadline=None,
              suppress_health_check=list(HealthCheck))
    @given(case=datasets())
    def check(case):
        files, changed = case
        folder = tmp_path_factory.mktemp("fuzz")
        _write(folder, files)
        try:
            observations, _, mixes = data.load_dataset(folder)
        except data.DataError as e:
            message = str(e)
            assert str(folder) in message, message
            named = [n for n in FILES if f"{folder / n}" in message]
            assert named, message
            if ", row " in message:
                line = int(message.split(", row ")[1].split(":")[0].split(",")[0].split(" ")[0])
                assert 1 <= line <= files[named[0]].count(b"\n") + files[named[0]].count(b"\r") + 1, message
            stats["named"] += 1
        else:
            _check_loaded(observations, mixes)
            stats["loaded"] += 1
        stats["malformed" if changed else "intact"] += 1

    check()
    print(f"\nfuzz: {sum(stats[k] for k in ('named', 'loaded'))} datasets, {stats['malformed']} changed "
          f"({stats['named']} refused with the file named, {stats['loaded']} loaded and in range)")
    assert stats["malformed"] >= 1000
    assert stats["named"] >= 500 and stats["loaded"] >= 50  # both outcomes are exercised


@pytest.fixture
def no_campaign(monkeypatch):
    """``extrudem compare`` in this process, with a campaign that fails the test if it is ever started."""
    from extrudem.runs import campaign
    started = []
    monkeypatch.setattr(campaign, "run", lambda *a, **k: started.append(a) or pytest.fail("a campaign started"))
    return started


def test_compare_on_malformed_datasets_exits_2_and_writes_nothing(tmp_path_factory, no_campaign, capsys):
    seen = collections.Counter()

    @settings(max_examples=60, derandomize=True, database=None, deadline=None, suppress_health_check=list(HealthCheck))
    @given(case=datasets())
    def check(case):
        files, _ = case
        folder = tmp_path_factory.mktemp("bad")
        _write(folder / "data", files)
        try:
            data.load_dataset(folder / "data")
            return  # a valid dataset would start a real campaign: not this test's business
        except data.DataError:
            pass
        out = folder / "out"
        assert cli.main(["compare", "--data", str(folder / "data"), "--preset", "test", "--out", str(out)]) == 2
        assert str(folder / "data") in capsys.readouterr().err
        assert not out.exists()
        seen["refused"] += 1

    check()
    assert seen["refused"] >= 30 and not no_campaign
