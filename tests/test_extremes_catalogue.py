"""docs/robustness.md is the extremes catalogue as a table: its rows name, in order, the cases of
test_extremes_lighting.py, test_extremes_raster.py, test_extremes_precision.py and test_extremes_camera.py."""
import re
from pathlib import Path

from tests import test_extremes_camera, test_extremes_lighting, test_extremes_precision, test_extremes_raster

CASES = [*test_extremes_lighting.CASES, *test_extremes_raster.CASES, *test_extremes_precision.CASES,
         *test_extremes_camera.CASES]


def test_the_robustness_table_lists_every_case():
    table = (Path(__file__).resolve().parent.parent / "docs" / "robustness.md").read_text()
    assert re.findall(r"^\| `([^`]+)` \|", table, flags=re.MULTILINE) == [case.name for case in CASES]
