"""Status-page benchmark, printed as JSON (medians): first render at 10,000 evaluations, memory.

- ``first_render_ms``: from navigation start to the study view drawn with
  every stored evaluation on the plot (``performance.mark("rotoropt:first-render")``
  of the page, read in headless Chromium), for a rotor study of
  ``--evaluations`` stored evaluations, each a copy of a real simulator result
  (the baseline blade's, with the objectives spread), one fresh browser per run,
  opened once it has started up (its processes idle: a fresh headless Chromium
  loads its own interface pages for a few seconds, which a user's running
  browser did long before);
- ``server_cpu_ms``, ``browser_cpu_ms``: the CPU time the API server and the
  browser (all its processes) used from navigation start until the page said
  it was ready (Linux ``/proc``): what a load costs, whatever the machine's load;
- ``resources`` (``--breakdown``): each run's requests, as the browser's
  resource timings (path, start, first byte, end, ms from navigation start; bytes);
- ``finished_ms``: ``GET /studies/{id}/finished`` (all rows) from the same server;
- ``soak``: with ``--soak-s`` > 0, the page refreshing every ``--soak-refresh-ms``
  while one evaluation finishes per second, then as long again with nothing new:
  the JS heap after a forced garbage collection at the start, the end of
  arrivals and the end.

Run: ``.venv/bin/python benchmarks/page.py [--evaluations 10000] [--runs 5] [--breakdown]
[--store FILE] [--soak-s 120]``
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "services"))  # the DevTools-protocol driver

from browser import Browser  # noqa: E402

from services.states import EvaluationState  # noqa: E402
from services.store import Evaluation, Store, result_digest, utcnow  # noqa: E402
from services.studies.spec import MAX_BUDGET, parse_spec  # noqa: E402
from services.transport import redis_server  # noqa: E402

SERVE = """
import sys, uvicorn
from services.api import create_app
from services.store import Store
uvicorn.run(create_app(Store(sys.argv[1])), host="127.0.0.1", port=int(sys.argv[2]),
            log_level="warning")
"""


def fill(store: Store, n: int, seed: int = 0) -> int:
    """A rotor study with ``n`` finished evaluations (copies of a real result); its id.

    ``n`` may exceed the spec's budget limit (the rows are written to the store
    directly): the page's load beyond what one study can hold today.
    """
    from simulator import evaluate
    from simulator.design import baseline_design

    result = evaluate(baseline_design()).to_dict()
    spec = parse_spec({"problem": "rotor", "kind": "passive", "initial_samples": 200,
                       "budget": min(max(n, 200), MAX_BUDGET)})
    study = store.create_study(spec.model_dump(mode="json"), "page benchmark")
    rng = np.random.default_rng(seed)
    design = baseline_design()
    jv, jp = result["objectives"]["vibration"], result["objectives"]["power"]
    rows = []
    for i in range(n):
        r = dict(result)
        r["objectives"] = {"vibration": float(jv * rng.uniform(0.6, 2)),
                           "power": float(jp * rng.uniform(0.95, 1.15))}
        rows.append(Evaluation(
            study_id=study.id, problem="rotor", design=design, config={}, options={},
            design_hash=f"bench-{i}", state=EvaluationState.DONE, attempts=1, max_attempts=3,
            result=r, phase=1, batch=0, finished_at=utcnow(), wall_s=1.0, **result_digest(r)))
    with store.write() as session:
        session.add_all(rows)
    return study.id


def serve(db: str) -> tuple[subprocess.Popen, str]:
    port = redis_server.free_port()
    proc = subprocess.Popen([sys.executable, "-c", SERVE, db, str(port)], cwd=ROOT)
    base = f"http://127.0.0.1:{port}"
    for _ in range(300):
        try:
            urllib.request.urlopen(base + "/health", timeout=1)
            return proc, base
        except OSError:
            time.sleep(0.1)
    raise RuntimeError("the api did not start")


BREAKDOWN = """JSON.stringify(performance.getEntriesByType('resource').map(r => [
  r.name.replace(location.origin, ''), Math.round(r.startTime), Math.round(r.responseStart),
  Math.round(r.responseEnd), r.encodedBodySize]))"""


def cpu_s(pids: list[int]) -> float:
    """CPU time (user and system) the processes ``pids`` have used so far, s (Linux)."""
    total = 0
    for pid in pids:
        try:
            fields = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()
        except OSError:  # it ended
            continue
        total += int(fields[11]) + int(fields[12])
    return total / os.sysconf("SC_CLK_TCK")


def tree(pid: int) -> list[int]:
    """``pid`` and its descendants (Linux)."""
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rpartition(")")[2].split()
        except OSError:
            continue
        children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    out, todo = [], [pid]
    while todo:
        out.append(todo.pop())
        todo.extend(children.get(out[-1], []))
    return out


def settle(pid: int, idle_s: float = 0.25, busy: float = 0.1, limit_s: float = 15.0) -> None:
    """Wait until the browser ``pid`` has started up: its processes use less than ``busy``
    of a core over ``idle_s`` (at most ``limit_s``). A fresh headless Chromium loads its own
    user interface pages for a few seconds after it starts; a user's running browser
    has done so long before a page is opened."""
    deadline = time.monotonic() + limit_s
    while time.monotonic() < deadline:
        before = cpu_s(tree(pid))
        time.sleep(idle_s)
        if cpu_s(tree(pid)) - before < busy * idle_s:
            return


def first_render(base: str, study: int, server: int) -> dict:
    """One load of the page in a fresh browser: ms to first render, the plot's caption, the
    resource timings (path, start, first byte, end in ms from navigation start, bytes)
    and the CPU time the server (pid ``server``) and the browser used meanwhile, ms."""
    with Browser() as browser:
        settle(browser.proc.pid)  # the browser's own start-up, before the clocks start
        pids = tree(browser.proc.pid)
        before = cpu_s([server]), cpu_s(pids)
        tab = browser.open(f"{base}/#study={study}")
        tab.wait("document.body && document.body.dataset.ready === '1'", 120)
        pids = sorted(set(pids) | set(tree(browser.proc.pid)))
        after = cpu_s([server]), cpu_s(pids)
        ms = tab.evaluate("performance.getEntriesByName('rotoropt:first-render')[0].startTime")
        caption = tab.evaluate("document.getElementById('plot-caption').textContent")
        resources = json.loads(tab.evaluate(BREAKDOWN))
    return {"ms": float(ms), "caption": caption, "resources": resources,
            "server_cpu_ms": 1e3 * (after[0] - before[0]),
            "browser_cpu_ms": 1e3 * (after[1] - before[1])}


def summary(values: list[float]) -> dict:
    return {"median": statistics.median(values), "min": min(values), "max": max(values),
            "runs": values}


def heap(tab) -> float:
    tab.send("HeapProfiler.collectGarbage")
    return tab.send("Runtime.getHeapUsage")["usedSize"] / 1e6


def soak(store: Store, base: str, study: int, seconds: float, refresh_ms: int) -> dict:
    """Heap of the page over ``seconds`` of arrivals and ``seconds`` without."""
    template = store.list_evaluations(study, None, 1, 0)[0][0]
    stop = threading.Event()

    def arrive():
        i = 0
        while not stop.wait(1.0):
            r = dict(template.result)
            e = Evaluation(study_id=study, problem="rotor", design=template.design, config={},
                           options={}, design_hash=f"soak-{i}", state=EvaluationState.DONE,
                           attempts=1, max_attempts=3, result=r, phase=1, batch=0,
                           finished_at=utcnow(), wall_s=1.0, **result_digest(r))
            with store.write() as session:
                session.add(e)
            i += 1

    with Browser() as browser:
        tab = browser.open(f"{base}/?refresh={refresh_ms}#study={study}")
        tab.wait("document.body && document.body.dataset.ready === '1'", 120)
        tab.send("HeapProfiler.enable")
        samples = {"start_mb": heap(tab)}
        writer = threading.Thread(target=arrive, daemon=True)
        writer.start()
        time.sleep(seconds)
        stop.set()
        writer.join()
        samples["after_arrivals_mb"] = heap(tab)
        time.sleep(seconds)
        samples["end_mb"] = heap(tab)
        samples["refreshes"] = int(tab.evaluate("document.body.dataset.refreshes"))
        samples["points"] = tab.evaluate("document.getElementById('plot-caption').textContent")
        samples["dom_nodes"] = tab.evaluate("document.getElementsByTagName('*').length")
    return samples


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--evaluations", type=int, default=10_000)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--breakdown", action="store_true",
                        help="print each run's resource timings")
    parser.add_argument("--store", help="a store file to keep: filled when missing, "
                        "reused (its newest study) when it exists")
    parser.add_argument("--soak-s", type=float, default=0.0)
    parser.add_argument("--soak-refresh-ms", type=int, default=100)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        db = args.store or str(Path(tmp) / "store.db")
        reuse = Path(db).exists()
        store = Store(db)
        study = store.list_studies(1, 0)[0][0].id if reuse else fill(store, args.evaluations)
        proc, base = serve(db)
        load = os.getloadavg()
        try:
            loads = [first_render(base, study, proc.pid) for _ in range(args.runs)]
            finished = []
            for _ in range(args.runs):
                t = time.perf_counter()
                urllib.request.urlopen(f"{base}/studies/{study}/finished", timeout=60).read()
                finished.append(1e3 * (time.perf_counter() - t))
            out = {
                "evaluations": args.evaluations,
                "first_render_ms": summary([r["ms"] for r in loads]),
                "server_cpu_ms": summary([r["server_cpu_ms"] for r in loads]),
                "browser_cpu_ms": summary([r["browser_cpu_ms"] for r in loads]),
                "plot": loads[-1]["caption"],
                "load": {"before": load, "after": os.getloadavg()},
                "finished_ms": {"median": statistics.median(finished), "min": min(finished),
                                "max": max(finished)},
            }
            if args.breakdown:
                out["resources"] = [r["resources"] for r in loads]
            if args.soak_s > 0:
                out["soak"] = soak(store, base, study, args.soak_s, args.soak_refresh_ms)
        finally:
            proc.terminate()
            proc.wait(10)
            store.close()
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
