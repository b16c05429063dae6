"""The API behind the status page, on a real SQLite file: compact rows, design detail, downloads."""

import base64
import csv
import hashlib
import io
import re

import pytest
from fastapi.testclient import TestClient
from service_helpers import new_study

from services.api import create_app
from services.states import EvaluationState
from services.store import Outcome, design_hash


@pytest.fixture
def client(store):
    with TestClient(create_app(store)) as c:
        yield c


def _study(store, n=6, finished=4):
    study = new_study(store, problem="zdt1", initial_samples=n, budget=n, name="<b>x</b>")
    rows = store.add_evaluations([
        {"study_id": study, "problem": "zdt1", "design": {"x1": i / n}, "design_hash": str(i)}
        for i in range(n)])
    for e in rows[:finished]:
        store.finish([Outcome(e.id, EvaluationState.DONE, {
            "converged": True, "objectives": {"f1": e.id * 0.1, "f2": 1.0 / e.id},
            "constraints": {"g": -1.0 if e.id % 2 else 0.5}})])
    return study, rows


def _rows(page):
    """The rows of a columnar answer, one dict per evaluation."""
    fields = [k for k, v in page.items() if isinstance(v, list) and k != "roles"]
    assert all(len(page[k]) == len(page["id"]) for k in fields)
    assert all(len(v) == len(page["id"]) for v in page["objectives"].values())
    return [{**{k: page[k][i] for k in fields},
             "objectives": {n: v[i] for n, v in page["objectives"].items()}}
            for i in range(len(page["id"]))]


def test_finished_rows_come_incrementally_from_a_cursor(client, store):
    study, rows = _study(store)
    first = client.get(f"/studies/{study}/finished").json()
    assert first["total"] == 4 and first["id"] == [e.id for e in rows[:4]]
    assert set(first) == {"total", "cursor", "roles", "id", "state", "phase", "batch", "attempts",
                          "converged", "feasible", "reason", "wall_s", "w_alpha", "objectives"}
    assert first["roles"] == ["ego"]
    row = _rows(first)[0]
    assert row["objectives"] == {"f1": pytest.approx(0.1), "f2": 1.0}
    assert row["feasible"] is True and first["feasible"][1] is False  # g = 0.5
    assert row["phase"] == 0 and row["w_alpha"] is None and row["converged"] is True
    none = client.get(f"/studies/{study}/finished", params={"after": first["cursor"]}).json()
    assert none["id"] == [] and none["objectives"] == {"f1": [], "f2": []}
    assert none["cursor"] == first["cursor"]
    store.finish([Outcome(rows[5].id, EvaluationState.FAILED, None, "<script>boom</script>")])
    later = client.get(f"/studies/{study}/finished", params={"after": first["cursor"]}).json()
    assert [(r["id"], r["state"], r["reason"], r["objectives"]) for r in _rows(later)] == [
        (rows[5].id, "failed", "<script>boom</script>", {"f1": None, "f2": None})]
    assert later["total"] == 5
    paged = client.get(f"/studies/{study}/finished", params={"limit": 2}).json()
    rest = client.get(f"/studies/{study}/finished", params={"after": paged["cursor"]}).json()
    assert paged["id"] + rest["id"] == first["id"] + later["id"]


@pytest.mark.parametrize("after", ["yesterday", "2026-13-01T00:00:00_3", "2026-01-01T00:00:00"])
def test_a_bad_cursor_is_a_422_naming_it(client, store, after):
    study, _ = _study(store)
    response = client.get(f"/studies/{study}/finished", params={"after": after})
    assert response.status_code == 422
    assert response.json()["detail"][0]["field"] == "after"


def test_the_page_policy_allows_its_one_inline_script_by_hash_and_no_other(client):
    page = client.get("/")
    (script,) = re.findall(r"<script>(.*?)</script>", page.text, re.S)
    digest = base64.b64encode(hashlib.sha256(script.encode()).digest()).decode()
    policy = [p.split() for p in page.headers["content-security-policy"].split(";")]
    assert ["script-src", "'self'", f"'sha256-{digest}'"] in policy


def test_latest_rows_are_the_newest_in_any_state(client, store):
    study, rows = _study(store)
    latest = client.get(f"/studies/{study}/latest", params={"limit": 3}).json()
    assert latest["id"] == [rows[5].id, rows[4].id, rows[3].id]
    assert latest["state"][0] == "pending" and latest["converged"][0] is None
    assert latest["objectives"]["f1"][0] is None and latest["objectives"]["f1"][2] is not None
    assert latest["total"] == 6
    assert client.get("/studies/999/latest").status_code == 404


def test_rows_of_a_controlled_study_carry_w_alpha_and_the_roles_of_its_phases(client, store):
    from simulator.design import baseline_design

    study = new_study(store, problem="rotor", kind="sequential", initial_samples=2, budget=2,
                      w_alpha=[0.5], sweep_designs=1)
    rows = store.add_evaluations([
        {"study_id": study, "problem": "rotor", "design": baseline_design(), "phase": 0,
         "design_hash": "b"},
        {"study_id": study, "problem": "rotor", "design": baseline_design(), "phase": 3,
         "options": {"control": {"mode": "hhc", "w_alpha": 0.5}}, "design_hash": "c"}])
    for e in rows:
        store.finish([Outcome(e.id, EvaluationState.DONE, {
            "converged": True, "objectives": {"vibration": 0.006, "power": 4.5e-4},
            "constraints": {}})])
    page = client.get(f"/studies/{study}/finished").json()
    assert page["roles"] == ["baseline", "ego", "sweep", "baseline"]
    assert page["phase"] == [0, 3] and page["w_alpha"] == [None, 0.5]
    assert page["objectives"]["vibration"] == [0.006, 0.006]


def test_design_detail_of_an_analytic_design(client, store):
    study, rows = _study(store)
    detail = client.get(f"/evaluations/{rows[1].id}/detail").json()
    assert detail["evaluation"]["id"] == rows[1].id and detail["role"] == "ego"
    assert [(c["name"], c["violated"]) for c in detail["constraints"]] == [("g", True)]
    bar = detail["variables"][0]
    assert (bar["name"], bar["lower"], bar["upper"], bar["value"]) == ("x1", 0.0, 1.0, 1 / 6)
    assert detail["frequency_placement"] is None and detail["baseline_id"] is None
    assert client.get("/evaluations/999/detail").status_code == 404
    assert client.get(f"/evaluations/{rows[1].id}/design.json").status_code == 404


def test_rotor_detail_has_the_baseline_reductions_and_the_placement_box(client, store):
    study = new_study(store, problem="rotor", kind="passive", initial_samples=2, budget=2)
    from simulator.design import baseline_design

    base, other = store.add_evaluations([
        {"study_id": study, "problem": "rotor", "design": baseline_design(), "phase": 0,
         "design_hash": "b"},
        {"study_id": study, "problem": "rotor", "design": {**baseline_design(), "mns": 0.1},
         "phase": 1, "design_hash": "o"}])
    for e, jv in ((base, 0.006), (other, 0.0045)):
        store.finish([Outcome(e.id, EvaluationState.DONE, {
            "converged": True, "objectives": {"vibration": jv, "power": 4.5e-4},
            "constraints": {"stress": -0.2}})])
    detail = client.get(f"/evaluations/{other.id}/detail").json()
    assert detail["baseline_id"] == base.id and detail["role"] == "ego"
    assert detail["reductions"] == {"vibration": pytest.approx(25.0), "power": pytest.approx(0.0)}
    box = detail["frequency_placement"]
    assert (box["lag"], box["flap"], box["torsion"]) == (
        {"lower": 0.5, "upper": 0.8}, {"lower": 1.05, "upper": 1.2}, {"lower": 2.5, "upper": 6.5})
    mns = next(v for v in detail["variables"] if v["name"] == "mns")
    assert (mns["value"], mns["baseline"], mns["upper"]) == (0.1, 0.0, 0.25)
    assert detail["simulate"].startswith(f"rotoropt simulate --config config-{other.id}.toml")
    design = client.get(f"/evaluations/{other.id}/design.json")
    assert design.json() == other.design
    assert "attachment" in design.headers["content-disposition"]
    toml = client.get(f"/evaluations/{other.id}/config.toml").text
    assert "[constraints]" in toml and "lag_min = 0.5" in toml


def test_study_downloads_are_what_the_api_lists(client, store):
    study, rows = _study(store)
    listed = client.get(f"/studies/{study}/evaluations", params={"limit": 1000}).json()
    download = client.get(f"/studies/{study}/evaluations.json")
    assert download.json() == listed
    assert f"study-{study}-evaluations.json" in download.headers["content-disposition"]
    table = list(csv.DictReader(io.StringIO(client.get(f"/studies/{study}/evaluations.csv").text)))
    assert [int(r["id"]) for r in table] == [e["id"] for e in listed["items"]]
    assert table[0]["f1"] == repr(0.1 * rows[0].id) and table[0]["feasible"] == "True"
    assert table[5]["state"] == "pending" and table[5]["f1"] == ""
    assert client.get("/studies/999/evaluations.csv").status_code == 404


def test_result_digest_columns_follow_the_result(store):
    study, rows = _study(store)
    e = store.get_evaluation(rows[0].id)
    assert (e.objectives, e.converged, e.feasible) == (
        {"f1": pytest.approx(0.1), "f2": 1.0}, True, True)
    assert store.get_evaluation(rows[1].id).feasible is False
    no_trim = {"converged": False, "reason": "no trim", "objectives": None}
    store.finish([Outcome(rows[4].id, EvaluationState.DONE, no_trim)])
    e = store.get_evaluation(rows[4].id)
    assert (e.objectives, e.converged, e.feasible) == (None, False, False)
    (again,) = store.add_evaluations([{"study_id": None, "problem": "zdt1",
                                       "design": rows[0].design,
                                       "design_hash": design_hash("zdt1", {}, {})}])
    assert again.feasible is None  # a new design, nothing reused
