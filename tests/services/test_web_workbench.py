"""The status page as a workbench, in headless Chromium on a real rotor study.

A sequential rotor study of six real evaluations (the baseline, three
initial designs, the best one with the flap under HHC at W_alpha = 0.5 and
the baseline under the same control), and a single analysis of the baseline
at C_W = 0.0055, whose retreating tip stalls (docs/response.md), run on the
embedded pool; the API
serves it on a real port and Chromium (over the DevTools protocol) clicks
what a rotor engineer would click: a Pareto point, then a second point with
shift held, the download links. Charts are checked by their pixels in a
screenshot.
"""

import csv
import io
import json
import subprocess
import sys
import threading
import urllib.request

import numpy as np
import pytest
from browser import CHROMIUM, Browser, pixels
from scipy import ndimage
from service_helpers import ROOT, new_study, python_env, wait_for

from services.store import Store, design_hash
from services.studies.loop import OptimizerService
from services.transport import EmbeddedBackend, redis_server
from simulator.design import baseline_design

pytestmark = [
    pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed"),
    pytest.mark.timeout(900),
]

NAME = "<img src=x onerror=alert(1)> rotor"
RED, GREY_BLUE = (214, 39, 40), (138, 169, 198)
BLUE_A, ORANGE_B, BASELINE = (31, 119, 180), (255, 127, 14), (140, 140, 140)
BOX, RESONANCE = (207, 232, 207), (246, 211, 208)


def _serve(store):
    import uvicorn

    from services.api import create_app

    port = redis_server.free_port()
    server = uvicorn.Server(
        uvicorn.Config(create_app(store), host="127.0.0.1", port=port, log_level="warning")
    )
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    wait_for(lambda: server.started, what="the api")
    return server, thread, f"http://127.0.0.1:{port}"


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The rotor study evaluated for real, and the API serving its store."""
    path = tmp_path_factory.mktemp("workbench")
    store = Store(str(path / "store.db"))
    study = new_study(store, problem="rotor", kind="sequential", name=NAME, initial_samples=3,
                      budget=3, batch_size=2, w_alpha=[0.5], sweep_designs=1, seed=3,
                      eval_timeout_s=600)
    heavy = {"flight": {"CW": 0.0055}}
    (stalled,) = store.add_evaluations([{
        "study_id": None, "problem": "rotor", "design": baseline_design(), "config": heavy,
        "options": {"eval_timeout_s": 600}, "design_hash": design_hash("rotor", {}, heavy)}])
    backend = EmbeddedBackend(2)
    OptimizerService(store, backend, poll_s=0.05).run(until_idle=True, deadline_s=600)
    backend.close()
    assert store.counts(study)["done"] == 6
    assert store.get_evaluation(stalled.id).state == "done"
    server, thread, base = _serve(store)
    yield {"base": base, "study": study, "store": store, "path": path, "stalled": stalled.id}
    server.should_exit = True
    thread.join(10)
    store.close()


def api(site, path):
    with urllib.request.urlopen(site["base"] + path, timeout=30) as response:
        return response.read()


@pytest.fixture(scope="module")
def page(site):
    """The study's page, its design panel opened on the Pareto point, then on a second design."""
    downloads = site["path"] / "downloads"
    downloads.mkdir()
    browser = Browser(size=(1280, 1000), downloads=downloads)
    tab = browser.open(f"{site['base']}/#study={site['study']}")
    tab.wait("document.body && document.body.dataset.ready === '1'", 60, "the first render")
    yield {"tab": tab, "browser": browser, "downloads": downloads}
    browser.close()


def markers(tab, color, tolerance, size=4):
    """Centres of the plot's disc markers of ``color`` (viewport coordinates), largest first."""
    tab.evaluate("window.scrollTo(0, 0)")
    rgb = tab.screenshot()
    box = tab.rect("#plot")
    inner = {**box, "y": box["y"] + 30, "height": box["height"] - 30}  # below the legend
    x0, y0 = int(inner["x"]), int(inner["y"])
    part = rgb[y0:y0 + int(inner["height"]), x0:x0 + int(inner["width"])]
    mask = (np.abs(part - color) < tolerance).all(axis=-1)
    # discs only: the lines of the Pareto front (2 px) and the rings (3 px) are opened away
    mask = ndimage.binary_opening(mask, structure=np.ones((size, size)))
    labels, n = ndimage.label(mask)
    sizes = ndimage.sum(mask, labels, range(1, n + 1))
    order = np.argsort(-sizes)
    centres = ndimage.center_of_mass(mask, labels, [int(i) + 1 for i in order])
    return [(x0 + cx, y0 + cy) for cy, cx in centres]


def card_ids(tab):
    return tab.evaluate("[...document.querySelectorAll('#panel .card')]"
                        ".map(c => Number(c.dataset.evaluation))")


def test_clicking_the_pareto_point_opens_its_design_with_hub_loads_and_frequencies(site, page):
    tab = page["tab"]
    study = json.loads(api(site, f"/studies/{site['study']}"))
    pareto = {p["evaluation_id"] for p in study["pareto"]}
    (x, y), *_ = markers(tab, RED, 30)
    tab.click(x, y)
    tab.wait("!!document.querySelector('#panel .card[data-slot=a]')", 30, "the design panel")
    (opened,) = card_ids(tab)
    assert opened in pareto
    assert tab.evaluate("document.querySelector('#panel .card .eval-id').textContent") == (
        f"evaluation {opened}")
    rgb = tab.screenshot()
    hub = tab.rect("#panel .card[data-slot=a] canvas.hub-loads")
    assert pixels(rgb, hub, BLUE_A) > 150, "no bars of the design on the hub-load chart"
    assert pixels(rgb, hub, BASELINE, 12) > 300, "no baseline bars on the hub-load chart"
    freq = tab.rect("#panel .card[data-slot=a] canvas.frequencies")
    assert pixels(rgb, freq, BOX, 8) > 2000, "no frequency-placement box"
    assert pixels(rgb, freq, RESONANCE, 8) > 300, "no n/rev resonance bands"
    assert pixels(rgb, freq, BLUE_A) > 200, "no frequencies of the design"
    control = tab.rect("#panel .card[data-slot=a] canvas.deflection")
    assert pixels(rgb, control, BLUE_A) > 300, "no flap deflection history"
    assert tab.errors() == []


def _map_pixels(tab, selector):
    rgb = tab.screenshot()
    box = tab.rect(selector)
    x0, y0 = int(box["x"]) + 60, int(box["y"])  # right of the colour bar
    part = rgb[y0:y0 + int(box["height"]), x0:x0 + int(box["width"]) - 60]
    r, g, b = part[..., 0], part[..., 1], part[..., 2]
    return {
        "positive": int(((r > g + 60) & (r > b + 40)).sum()),
        "negative": int(((b > r + 60) & (b > g + 20)).sum()),
        "boundary": int((part < 20).all(axis=-1).sum()),
        "reverse": int((abs(part - 217) < 4).all(axis=-1).sum()),
    }


def _largest_margin(result):
    grid = result["aoa_map"]
    return max(a - s for row, stall in zip(grid["alpha_deg"], grid["alpha_stall_deg"], strict=True)
               for a, s in zip(row, stall, strict=True) if a is not None)


def test_the_angle_of_attack_map_is_drawn_with_the_stall_boundary(site, page):
    """The Pareto design's map, with a boundary where its grid crosses alpha_stall; the
    baseline at C_W = 0.0055 stalls at the retreating tip: the boundary is drawn."""
    tab = page["tab"]
    a = card_ids(tab)[0]
    drawn = _map_pixels(tab, "#panel .card[data-slot=a] canvas.aoa-map")
    result = json.loads(api(site, f"/evaluations/{a}"))["result"]
    assert drawn["positive"] > 3000 and drawn["negative"] > 100 and drawn["reverse"] > 100
    if _largest_margin(result) < 0:  # below static stall everywhere on the map
        assert drawn["boundary"] < 50

    heavy = page["browser"].open(f"{site['base']}/#study={site['study']}&a={site['stalled']}")
    heavy.wait(f"document.body.dataset.ready === '1' && "
               f"document.querySelector('#panel .card')?.dataset.evaluation == {site['stalled']}",
               60, "the panel of the stalled design")
    stalled = _map_pixels(heavy, "#panel .card[data-slot=a] canvas.aoa-map")
    result = json.loads(api(site, f"/evaluations/{site['stalled']}"))["result"]
    assert _largest_margin(result) > 0.5
    assert stalled["boundary"] > 50, "no static-stall boundary"
    text = heavy.evaluate("document.querySelector('#panel .card').textContent")
    assert f"{_largest_margin(result):+.2f} deg" in text
    assert heavy.errors() == []


def test_two_designs_side_by_side(site, page):
    tab = page["tab"]
    a = card_ids(tab)[0]
    (x, y), *_ = markers(tab, GREY_BLUE, 20)
    tab.click(x, y, shift=True)
    tab.wait("document.querySelectorAll('#panel .card').length === 2", 30, "the second design")
    first, second = card_ids(tab)
    assert first == a and second != a
    box_a = tab.rect("#panel .card[data-slot=a]")
    box_b = tab.rect("#panel .card[data-slot=b]")
    assert box_b["x"] >= box_a["x"] + box_a["width"] and abs(box_b["y"] - box_a["y"]) < 1
    compare = tab.evaluate("document.querySelector('#panel .compare').textContent")
    assert f"A (evaluation {a}) against B (evaluation {second})" in compare
    rgb = tab.screenshot()
    hub_b = tab.rect("#panel .card[data-slot=b] canvas.hub-loads")
    assert pixels(rgb, hub_b, ORANGE_B) > 150
    ring = markers(tab, ORANGE_B, 30, size=2)
    assert ring, "the second design is not marked on the plot"


def _download(page, selector):
    """Click a link and return the downloaded file's bytes."""
    browser, tab = page["browser"], page["tab"]
    seen = len(browser.events)
    tab.click_element(selector)
    guid = None

    def done():
        nonlocal guid
        browser.pump(0.2)
        for e in browser.events[seen:]:
            if e.get("method") == "Browser.downloadWillBegin":
                guid = e["params"]["guid"]
            if (e.get("method") == "Browser.downloadProgress" and e["params"]["guid"] == guid
                    and e["params"]["state"] == "completed"):
                return True
        return False

    wait_for(done, timeout_s=60, what=f"the download of {selector}")
    return (page["downloads"] / guid).read_bytes()


def test_downloads_return_what_the_api_returns(site, page, tmp_path):
    study = site["study"]
    listed = json.loads(api(site, f"/studies/{study}/evaluations?limit=1000"))
    assert json.loads(_download(page, "#download-json")) == listed

    rows = list(csv.DictReader(io.StringIO(_download(page, "#download-csv").decode())))
    assert [int(r["id"]) for r in rows] == [e["id"] for e in listed["items"]]
    for row, e in zip(rows, listed["items"], strict=True):
        assert float(row["vibration"]) == e["result"]["objectives"]["vibration"]
        assert float(row["power_kW"]) == e["result"]["rotor"]["power_kW"]
        assert row["role"] in ("baseline", "ego", "sweep")

    b = card_ids(page["tab"])[1]
    design = json.loads(_download(page, "#panel .card[data-slot=b] a[download^=design]"))
    evaluation = json.loads(api(site, f"/evaluations/{b}"))
    assert design == evaluation["design"]
    config = _download(page, "#panel .card[data-slot=b] a[download^=config]")
    (tmp_path / "design.json").write_text(json.dumps(design))
    (tmp_path / "config.toml").write_bytes(config)
    out = subprocess.run(
        [sys.executable, "-m", "services.cli", "simulate", "--json",
         "--design", str(tmp_path / "design.json"), "--config", str(tmp_path / "config.toml")],
        cwd=ROOT, env=python_env(), capture_output=True, text=True, timeout=600,
    )
    assert out.returncode == 0, out.stderr
    again = json.loads(out.stdout)
    for name, value in evaluation["result"]["objectives"].items():
        assert again["objectives"][name] == pytest.approx(value, rel=1e-6)


def test_everything_is_escaped_and_nothing_leaves_the_server(site, page):
    tab = page["tab"]
    dom = tab.evaluate("document.documentElement.outerHTML")
    assert "&lt;img src=x onerror=alert(1)&gt; rotor" in dom
    assert "<img" not in dom
    assert tab.evaluate("document.querySelectorAll('img, iframe, object, embed').length") == 0
    requests = tab.requests()
    assert requests and all(u.startswith(site["base"] + "/") for u in requests), requests
    # the inline script that asks for the first answers ran (the policy names its hash), and
    # the page took its answers instead of asking again: the rows were asked for once
    assert tab.evaluate("window.rotoroptEarly instanceof Map")
    assert len([u for u in requests if "/finished" in u and "after=" not in u]) == 1, requests
    static = ROOT / "services" / "api" / "static"
    for f in static.iterdir():
        assert "://" not in f.read_text(), f"{f.name} names an external resource"
    assert tab.errors() == []
