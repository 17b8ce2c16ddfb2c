"""`sratrl view` in a real headless Chromium: load the page, step it with its buttons, check the DOM, screenshot."""

import json
import os
import re
import shutil
import subprocess

import pytest

CLI = os.environ["SRATRL_CLI"]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def chromium(url, *flags):
    if CHROMIUM is None:
        pytest.fail("chromium not installed (scripts/install-deps.sh installs it)")
    cmd = [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
           "--virtual-time-budget=3000", *flags, url]
    return subprocess.run(cmd, check=True, capture_output=True, text=True, timeout=120).stdout


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    d = tmp_path_factory.mktemp("viewer")
    for policy, seed in (("expert", 3), ("random", 3)):
        subprocess.run([CLI, "rollout", "--policy", policy, "--density", "high", "--episodes", "1", "--seed",
                        str(seed), "--json-out", str(d / f"{policy}.json")], check=True, capture_output=True)
    subprocess.run([CLI, "view", str(d / "expert.json"), str(d / "random.json"), "--label", "expert", "--label",
                    "random", "--out", str(d / "ep.html")], check=True, capture_output=True)
    return d


def element(dom, id_):
    m = re.search(rf'id="{re.escape(id_)}"[^>]*>([^<]*)<', dom)
    assert m, f"no element #{id_}"
    return m.group(1)


def test_the_page_is_self_contained(page):
    html = (page / "ep.html").read_text()
    assert not re.search(r'(src|href)\s*=\s*"(https?:)?//', html)
    assert "fetch(" not in html and "XMLHttpRequest" not in html


def test_buttons_step_the_episode_and_the_dom_shows_that_steps_values(page):
    expert = json.loads((page / "expert.json").read_text())["steps"]
    dom = chromium(f"file://{page / 'ep.html'}#step=9&press=next,next,prev", "--dump-dom")
    assert 'data-ready="1"' in dom
    assert element(dom, "step") == "10"
    s = expert[10]
    assert element(dom, "reward-0") == f"{s['reward']:.3f}"
    assert element(dom, "cost-0") == f"{s['cost']:.3f}"
    assert element(dom, "action-0") == ["LANE_LEFT", "IDLE", "LANE_RIGHT", "FASTER", "SLOWER"][s["action"]]
    assert element(dom, "return-0") == f"{sum(x['reward'] for x in expert[1:11]):.3f}"
    assert re.search(r'<tr id="row-0-10" class="current"', dom)
    # The second episode (random, crashed early) holds its last step.
    random_steps = json.loads((page / "random.json").read_text())["steps"]
    assert len(random_steps) < 11 and element(dom, "end-1") == "crashed"


def test_scrubbing_past_the_end_clamps_and_play_stops_at_the_end(page):
    dom = chromium(f"file://{page / 'ep.html'}#step=999", "--dump-dom")
    assert element(dom, "step") == element(dom, "last") == "30"
    dom = chromium(f"file://{page / 'ep.html'}#step=28&play=1&speed=4", "--dump-dom")
    assert element(dom, "step") == "30" and element(dom, "play") == "play"


def test_screenshot(page):
    out = page / "viewer.png"
    chromium(f"file://{page / 'ep.html'}#step=10", f"--screenshot={out}", "--window-size=1000,760")
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10000
    if os.environ.get("SRATRL_SCREENSHOT_OUT"):
        shutil.copy(out, os.environ["SRATRL_SCREENSHOT_OUT"])
