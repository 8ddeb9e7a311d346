"""The ledger of model versions: one row per version, replaced not repeated, and its plot."""
from extrudem.evidence import ledger


def test_versions_are_recorded_once_in_order_and_plotted(tmp_path):
    path = tmp_path / "ledger.csv"
    ledger.record(path, "base", "", "test", 1, 12, 40.0, 3.33, 0.2, 5, "data")
    ledger.record(path, "+ wall-slip", "wall-slip.yieldStress=300", "test", 1, 12, 11.0, 1.0, 0.05, 0, "data")
    ledger.record(path, "base", "", "test", 1, 12, 39.0, 3.25, 0.19, 5, "data")  # redone: replaced where it stands
    rows = ledger.read(path)
    assert [r["version"] for r in rows] == ["base", "+ wall-slip"]
    assert rows[0]["effects"] == "none" and rows[1]["effects"] == "wall-slip.yieldStress=300"
    assert float(rows[0]["chi2"]) == 39.0
    png = ledger.plot(path, tmp_path / "ledger.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*part*"))
