"""`hsl run --trace DIR --frames`: pictures next to the trace, shown at the right steps."""

from __future__ import annotations

import json

from hsl.cli.main import main
from hsl.demos import frames
from hsl.demos.format import load_set
from hsl.view.browser import open_page


def test_run_records_one_frame_after_reset_and_each_action(tmp_path, capsys):
    assert main(["run", "programs/examples/reach.hsl", "reach", "--teacher", "oracle",
                 "--trace", str(tmp_path), "--frames"]) == 0
    (demo,) = load_set(tmp_path)
    doc = json.loads((frames.folder_for(demo.path) / frames.INDEX).read_text())
    actions = [i for i, s in enumerate(demo.steps) if s.op in ("Sense", "Move")]
    assert [f["step"] for f in doc["frames"]] == [0] + [i + 1 for i in actions]
    assert doc["trace"] == demo.path.name and doc["size"] == list(frames.SIZE)
    assert main(["run", "programs/examples/reach.hsl", "reach", "--frames"]) == 2
    assert "needs --trace" in capsys.readouterr().err


def test_the_frame_of_a_selected_step_is_shown(browser, tmp_path):
    from selenium.webdriver.common.by import By
    assert main(["run", "programs/examples/reach.hsl", "reach", "--teacher", "oracle",
                 "--trace", str(tmp_path / "d"), "--frames"]) == 0
    out = tmp_path / "v.html"
    assert main(["view", str(tmp_path / "d"), "-o", str(out)]) == 0
    open_page(browser, out)
    browser.find_element(By.CSS_SELECTOR, ".steps .vrow[data-step='2']").click()
    img = browser.find_element(By.CSS_SELECTOR, "#details img.frame")
    assert img.get_attribute("src").startswith("data:image/jpeg;base64,")
    assert browser.execute_script("return arguments[0].naturalWidth", img) == frames.SIZE[0]
    assert "the world as step 1" in browser.find_element(By.ID, "details").text
