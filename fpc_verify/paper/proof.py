"""The step engine: the paper's proofs as lists of checkable steps, and the report over them.

A :class:`Step` records one claim of a proof: its id, the paper's equation number, the claim as a
sympy object, its kind (identity, inequality, definiteness, implication, definition, lemma), what
it assumes, which earlier steps it uses, and a ``check`` callable that decides it. A step printed
in the paper that turns out false is ``refuted`` with evidence; a corrected step beside it names
it in ``corrects`` and replaces it for everything downstream.

A step that applies a theorem of the literature names it in ``cites`` (e.g. "LaSalle's
invariance principle (Khalil, Thm 4.4)"); its status is ``cited`` only when every step in its
``uses`` is ``proved`` or ``cited``, else it inherits the weakest of them (refuted, error, not
refuted). A check that raises is ``error`` with its message, never a weak success.

The proof modules live in :mod:`fpc_verify.paper.proofs` (installed with the package); the
top-level ``proofs/`` holds the documents generated from them
(:mod:`fpc_verify.paper.proof_docs`). Each module defines ``TITLE``, ``CONCLUSION`` (the ids of
its final steps) and ``steps() -> list[Step]``.

Public API
----------
``run_steps(modules=None) -> list[StepResult]``, ``check_all(robots, scenarios) -> ProofReport``,
``ProofReport.to_dict()``, ``ProofReport.corrected_steps()`` (refuted id -> correcting id),
``ProofReport.refuted_steps()``, ``ProofReport.required_steps()``, ``ProofReport.tally()``,
``ProofReport.exit_code()``.
"""

from __future__ import annotations

import importlib
import pkgutil
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, replace

import sympy as sp

from fpc_verify.kernel.status import (
    CITED,
    ERROR,
    NOT_REFUTED,
    PROVED,
    REFUTED,
    check_status,
)
from fpc_verify.kernel.steps import established, weakest
from fpc_verify.parallel import run_jobs

KINDS = ("identity", "inequality", "definiteness", "implication", "definition", "lemma")


@dataclass(frozen=True)
class Outcome:
    """What a step's check returns: a status, a one-line evidence and how it was checked."""

    status: str
    evidence: str
    method: str = ""

    def __post_init__(self):
        check_status(self.status)


@dataclass(frozen=True)
class Step:
    """One claim of a proof.

    Parameters
    ----------
    id
        Stable id, e.g. ``"P1.33"``; a correction of a printed step gets a ``c`` suffix.
    equation
        The paper's equation number(s), e.g. ``"(33)"``, or ``""`` for an added step.
    kind
        One of :data:`KINDS`.
    statement
        One line in words.
    claim
        A zero-argument callable returning the claim as a sympy object (lazily built).
    check
        A zero-argument callable returning an :class:`Outcome`.
    assumes
        Hypotheses in words (the paper's assumption or property numbers where they exist).
    uses
        Ids of earlier steps this one rests on.
    corrects
        Id of the refuted printed step this one replaces.
    printed
        True when the step is the paper's own claim; False for added or corrected steps.
    cites
        For a step that applies a theorem: its name and a reference. Its check returns
        ``cited`` (or ``refuted`` when a corroborating computation finds a counterexample).
    """

    id: str
    equation: str
    kind: str
    statement: str
    claim: Callable[[], sp.Basic]
    check: Callable[[], Outcome]
    assumes: tuple[str, ...] = ()
    uses: tuple[str, ...] = ()
    corrects: str | None = None
    printed: bool = True
    cites: str | None = None

    def __post_init__(self):
        if self.cites is not None and not self.uses:
            raise ValueError(f"step {self.id}: a cited theorem needs the steps it is applied to")
        if self.kind not in KINDS:
            raise ValueError(f"step {self.id}: kind must be one of {KINDS}, got {self.kind!r}")


@dataclass(frozen=True)
class StepResult:
    """A checked step: everything of :class:`Step` as data, plus status and evidence."""

    id: str
    equation: str
    kind: str
    statement: str
    claim: str
    status: str
    evidence: str
    method: str
    assumptions: tuple[str, ...]
    uses: tuple[str, ...]
    corrects: str | None
    printed: bool
    module: str
    seconds: float
    cites: str | None = None

    def to_dict(self) -> dict:
        """The JSON object of ``check-proofs --json`` for one step."""
        out = {
            "id": self.id,
            "equation": self.equation,
            "kind": self.kind,
            "claim": self.claim,
            "status": self.status,
            "evidence": self.evidence,
            "method": self.method,
            "assumptions": list(self.assumptions),
            "corrects": self.corrects,
            "uses": list(self.uses),
            "seconds": round(self.seconds, 4),
        }
        if self.cites is not None:
            out["cites"] = self.cites
        return out


@dataclass(frozen=True)
class AssumptionCheck:
    """Does an assumption a step needs hold for a bundled scenario (or robot)?

    ``holds`` is True, False, or None when it could not be decided. ``required`` marks
    assumptions the corrected conclusion needs, so a violation fails the run.
    """

    assumption: str
    scenario: str
    holds: bool | None
    evidence: str
    required: bool = True

    def to_dict(self) -> dict:
        return {
            "assumption": self.assumption,
            "scenario": self.scenario,
            "holds": self.holds,
            "evidence": self.evidence,
        }


def proof_modules() -> list:
    """The proof modules of :mod:`fpc_verify.paper.proofs`, in the order of the paper."""
    from fpc_verify.paper import proofs

    mods = []
    for info in pkgutil.iter_modules(proofs.__path__):
        if not info.name.startswith("_"):
            mod = importlib.import_module(f"{proofs.__name__}.{info.name}")
            if hasattr(mod, "steps") and hasattr(mod, "CONCLUSION"):
                mods.append(mod)
    return sorted(mods, key=lambda m: getattr(m, "ORDER", 99))


def _claim_text(step: Step) -> str:
    try:
        return " ".join(sp.sstr(step.claim()).split())
    except Exception as exc:  # a display problem must not hide the verdict
        return f"<claim not printable: {type(exc).__name__}: {exc}>"


def run_step(step: Step, module: str = "") -> StepResult:
    """Check one step; an exception in a check is reported as ``error`` with its message."""
    t0 = time.perf_counter()
    try:
        out = step.check()
        if out.status == CITED and step.cites is None:
            raise ValueError("check returned 'cited' but the step cites no theorem")
        if out.status == PROVED and step.cites is not None:
            raise ValueError("a step that cites a theorem cannot be 'proved'")
    except Exception as exc:  # noqa: BLE001 - keep going: one broken check must not hide others
        out = Outcome(ERROR, f"check failed: {type(exc).__name__}: {exc}", "error")
    return StepResult(
        id=step.id,
        equation=step.equation,
        kind=step.kind,
        statement=step.statement,
        claim=_claim_text(step),
        status=out.status,
        evidence=out.evidence,
        method=out.method,
        assumptions=step.assumes,
        uses=step.uses,
        corrects=step.corrects,
        printed=step.printed,
        module=module,
        seconds=time.perf_counter() - t0,
        cites=step.cites,
    )


def settle_citations(results: list[StepResult]) -> list[StepResult]:
    """A ``cited`` step stands only if every step it uses is proved or cited.

    Otherwise it takes the weakest status among them (refuted > error > not refuted) and its
    evidence names them. A used id that no step has is an ``error``.
    """
    by = {r.id: r for r in results}
    done: dict[str, StepResult] = {}

    def settle(sid: str, path: tuple[str, ...]) -> StepResult | None:
        if sid in done:
            return done[sid]
        r = by.get(sid)
        if r is None or r.status != CITED:
            return r
        if sid in path:
            return replace(r, status=ERROR, evidence=f"circular citation: {' -> '.join(path)}")
        bad, missing = [], []
        for u in r.uses:
            ur = settle(u, (*path, sid))
            if ur is None:
                missing.append(u)
            elif not established(ur.status):
                bad.append((u, ur.status))
        if missing:
            new = replace(r, status=ERROR, evidence=f"uses unknown step(s) {', '.join(missing)}")
        elif bad:
            why = ", ".join(f"{u} {st}" for u, st in bad)
            new = replace(
                r,
                status=weakest(st for _, st in bad),
                evidence=f"{r.cites} not applicable: it uses {why}; {r.evidence}",
            )
        else:
            new = r
        done[sid] = new
        return new

    return [settle(r.id, ()) or r for r in results]


_RESULTS: dict[tuple, tuple[list[StepResult], list[str]]] = {}


#: Rough seconds of each proof module (measured on the 2-core machine; 1 if absent): jobs
#: are handed to the workers costliest first, so the two processes finish close together.
#: Rough seconds per proof module (the order of the jobs: costliest first; measured, idle)
COST = {
    "property7": 3.7,
    "proposition1_vdot": 3.6,
    "proposition1": 1.1,
    "section4": 0.85,
    "single_matrix": 0.4,
    "proposition1_wall": 0.3,
    "proposition1_prime": 0.3,
    "appendix_b": 0.15,
    "epsilon": 0.05,
    "section5": 0.01,
}


def _module_jobs(mods) -> dict:
    """One job per proof module (its steps share memoised derivations), costliest first."""

    def job(mod):
        name = mod.__name__.rsplit(".", 1)[-1]
        return [run_step(step, name) for step in mod.steps()]

    order = sorted(mods, key=lambda m: -COST.get(m.__name__.rsplit(".", 1)[-1], 1.0))
    return {m.__name__: (lambda m=m: job(m)) for m in order}


def run_steps(
    modules: Sequence | None = None, reuse: bool = True, workers: int | None = 1
) -> tuple[list[StepResult], list[str]]:
    """Run every step of the proof modules; returns (results, conclusion ids).

    The steps are robot-independent and deterministic, so one process checks them once
    (``reuse=False`` forces a new run). ``workers``: processes the modules are checked in
    (:func:`fpc_verify.parallel.run_jobs`; ``None``: the default, 2); the results are the same.
    """
    mods = list(modules) if modules is not None else proof_modules()
    key = tuple((m.__name__, id(m)) for m in mods)
    if reuse and key in _RESULTS:
        res, conc = _RESULTS[key]
        return list(res), list(conc)
    done = run_jobs(_module_jobs(mods), workers)
    results, conclusions = [], []
    for mod in mods:
        results.extend(done[mod.__name__])
        conclusions.extend(mod.CONCLUSION)
    _check_ids(results)
    results = settle_citations(results)
    _RESULTS[key] = (list(results), list(conclusions))
    return results, conclusions


def _check_ids(results) -> None:
    ids = [r.id for r in results]
    dup = {i for i in ids if ids.count(i) > 1}
    if dup:
        raise ValueError(f"duplicate step ids: {sorted(dup)}")


def run_only(ids: Iterable[str]) -> dict[str, StepResult]:
    """Check only the steps ``ids`` (and, for cited ones, the steps they use, recursively).

    Results of a full :func:`run_steps` in this process are reused. Returns id -> result; an
    id that no step has is absent.
    """
    # only a run of every proof module can answer for any id (not, say, a run of two modules)
    full = _RESULTS.get(tuple((m.__name__, id(m)) for m in proof_modules()))
    if full is not None:
        by = {r.id: r for r in full[0]}
        return {i: by[i] for i in ids if i in by}
    steps = {}
    for mod in proof_modules():
        name = mod.__name__.rsplit(".", 1)[-1]
        for step in mod.steps():
            steps[step.id] = (step, name)
    todo, need = list(ids), []
    while todo:
        sid = todo.pop()
        if sid in need or sid not in steps:
            continue
        need.append(sid)
        if steps[sid][0].cites is not None:
            todo.extend(steps[sid][0].uses)
    results = [run_step(*steps[sid]) for sid in steps if sid in need]
    return {r.id: r for r in settle_citations(results) if r.id in set(ids)}


@dataclass
class ProofReport:
    """All step results, assumption checks and robot checks of one ``check-proofs`` run."""

    steps: list[StepResult]
    conclusions: list[str]
    assumption_checks: list[AssumptionCheck] = field(default_factory=list)
    robot_checks: dict[str, list] = field(default_factory=dict)
    seconds: float = 0.0
    #: wall seconds of each independent part (proof module, robot, scenario) in its process
    job_seconds: dict[str, float] = field(default_factory=dict)

    def by_id(self) -> dict[str, StepResult]:
        return {s.id: s for s in self.steps}

    def refuted_steps(self) -> list[StepResult]:
        return [s for s in self.steps if s.status == REFUTED]

    def corrected_steps(self) -> dict[str, str]:
        """Refuted step id -> id of the step that corrects it (and is used downstream)."""
        return {s.corrects: s.id for s in self.steps if s.corrects}

    def resolve(self, step_id: str) -> str:
        """The id actually used for ``step_id``: its correction if it was not established."""
        seen = set()
        corr = self.corrected_steps()
        st = self.by_id()
        while step_id in corr and st.get(step_id) and not established(st[step_id].status):
            if step_id in seen:
                break
            seen.add(step_id)
            step_id = corr[step_id]
        return step_id

    def required_steps(self, conclusions: Iterable[str] | None = None) -> list[str]:
        """Ids of every step the conclusions (default: the final ones) rest on, corrected."""
        roots = self.conclusions if conclusions is None else list(conclusions)
        st, out, stack = self.by_id(), [], [self.resolve(c) for c in roots]
        while stack:
            sid = stack.pop()
            if sid in out:
                continue
            out.append(sid)
            if sid in st:
                stack.extend(self.resolve(u) for u in st[sid].uses)
        return out

    def tally(self, conclusions: Iterable[str] | None = None) -> dict:
        """How the conclusions (default: all) rest on the steps: counts by status, cited theorems.

        Returns ``{"steps": n, "proved": n, "cited": n, "other": n, "cites": [...]}`` over the
        steps :meth:`required_steps` names; ``cites`` lists each cited theorem once with the
        ids of the steps that cite it.
        """
        st = self.by_id()
        used = [st[s] for s in self.required_steps(conclusions) if s in st]
        cites: dict[str, list[str]] = {}
        for s in sorted(used, key=lambda s: [r.id for r in self.steps].index(s.id)):
            if s.cites:
                cites.setdefault(s.cites, []).append(s.id)
        return {
            "steps": len(used),
            "proved": sum(s.status == PROVED for s in used),
            "cited": sum(s.status == CITED for s in used),
            "other": sum(not established(s.status) for s in used),
            "cites": [{"theorem": k, "steps": v} for k, v in cites.items()],
        }

    def errors(self) -> list[StepResult]:
        """Steps whose check failed to run (``error``), wherever they are."""
        return [s for s in self.steps if s.status == ERROR]

    def failures(self) -> list[str]:
        """Why the run does not establish its conclusion (empty when it does)."""
        st, bad = self.by_id(), []
        required = self.required_steps()
        for sid in required:
            s = st.get(sid)
            if s is None:
                bad.append(f"{sid}: step missing")
            elif not established(s.status):
                bad.append(f"{sid} {s.equation}: {s.status}")
        for s in self.errors():
            if s.id not in required:
                bad.append(f"{s.id} {s.equation}: error: {s.evidence}")
        for a in self.assumption_checks:
            if a.required and a.holds is not True:
                verdict = "fails" if a.holds is False else "undecided"
                bad.append(f"{a.scenario}: {a.assumption} {verdict}")
        for robot, checks in self.robot_checks.items():
            for c in checks:
                if c.required and c.status != PROVED:
                    bad.append(f"{robot}: {c.id} {c.status}")
                elif c.status == ERROR:
                    bad.append(f"{robot}: {c.id} error")
        return bad

    def exit_code(self) -> int:
        """0 when every step used by the conclusions is proved or cited (after corrections) and
        no check failed to run, else 1."""
        return 0 if not self.failures() else 1

    def to_dict(self) -> dict:
        """The JSON of ``check-proofs --json``."""
        return {
            "steps": [s.to_dict() for s in self.steps],
            "assumption_checks": [a.to_dict() for a in self.assumption_checks],
            "robot_checks": {k: [_timed(c) for c in v] for k, v in self.robot_checks.items()},
            "conclusions": {
                c: {"uses": self.resolve(c), **self.tally([c])} for c in self.conclusions
            },
            "tally": self.tally(),
            "seconds": round(self.seconds, 3),
        }


def _timed(check) -> dict:
    """A robot check's JSON with its ``seconds`` (as every step has)."""
    d = check.to_dict()
    secs = getattr(check, "seconds", None)
    if "seconds" not in d and isinstance(secs, int | float):
        d["seconds"] = round(float(secs), 4)
    return d


def check_all(
    robots: Iterable = (),
    scenarios: Iterable = (),
    modules: Sequence | None = None,
    workers: int | None = None,
) -> ProofReport:
    """Run the paper's steps, the robot checks of every robot and the scenario assumption checks.

    Parameters
    ----------
    robots
        :class:`~fpc_verify.model.robot.Robot` objects, checked on their whole configuration space.
    scenarios
        :class:`~fpc_verify.model.scenario.Scenario` objects: their robot is checked on the
        scenario's
        workspace, and the assumptions of the proof are tested against the scenario.
    workers
        Processes the independent parts (proof modules, robots, scenarios) are checked in
        (:func:`fpc_verify.parallel.run_jobs`; default 2, ``FPC_VERIFY_WORKERS``); the report
        is the same as with one.
    """
    t0 = time.perf_counter()
    jobs, cost, assemble = check_jobs(robots, scenarios, modules)
    # Costliest first, so that the two workers finish close together.
    order = sorted(jobs, key=lambda k: -cost[k])
    done = run_jobs({k: (lambda k=k: _with_seconds(jobs[k])) for k in order}, workers)
    report = assemble({k: v[1] for k, v in done.items()})
    report.job_seconds = {k: v[0] for k, v in done.items()}
    report.seconds = time.perf_counter() - t0
    return report


def _with_seconds(job):
    t = time.perf_counter()
    out = job()
    return time.perf_counter() - t, out


def check_jobs(robots: Iterable = (), scenarios: Iterable = (), modules: Sequence | None = None):
    """The independent parts of :func:`check_all` as jobs for :func:`fpc_verify.parallel.run_jobs`.

    Returns ``(jobs, cost, assemble)``: ``{name: job}``, ``{name: rough seconds}`` (for the
    order), and ``assemble(done) -> ProofReport`` from the finished ``{name: result}`` (it may
    hold other jobs too, e.g. the report's certificate). ``seconds`` is left to the caller.
    """
    from fpc_verify.paper.proofs.scenario_checks import check_scenario
    from fpc_verify.paper.robot_checks import check_robot

    mods = list(modules) if modules is not None else proof_modules()
    key = tuple((m.__name__, id(m)) for m in mods)
    robots, scenarios = list(robots), list(scenarios)
    jobs = {} if key in _RESULTS else _module_jobs(mods)
    cost = {name: COST.get(name.rsplit(".", 1)[-1], 0.5) for name in jobs}
    # A scenario whose robot is one of ``robots`` (the same model) gets only the checks that
    # depend on its box; the identities are taken from that robot's global run.
    same = _same_robots(robots, scenarios)
    # Scenario and robot checks are independent of the steps and of each other.
    for i, sc in enumerate(scenarios):
        jobs[f"scenario {i}"] = lambda sc=sc, only=i in same: (
            check_robot(sc.robot, sc.workspace, workspace_only=only),
            check_scenario(sc),
        )
        cost[f"scenario {i}"] = (1.0 if i in same else 9.0) if sc.robot.n > 2 else 0.5
    for i, r in enumerate(robots):
        jobs[f"robot {i}"] = lambda r=r: check_robot(r)
        cost[f"robot {i}"] = 8.0 if r.n > 2 else 0.3

    def assemble(done: dict) -> ProofReport:
        if key not in _RESULTS:
            _store(key, mods, done)
        results, conclusions = run_steps(mods)
        report = ProofReport(results, conclusions)
        for i, r in enumerate(robots):
            report.robot_checks[r.source] = done[f"robot {i}"]
        for i, sc in enumerate(scenarios):
            rc, ac = done[f"scenario {i}"]
            if i in same:
                rc = _merge_checks(done[f"robot {same[i]}"], rc, sc)
            report.robot_checks[f"{sc.robot.source} on {sc.source}"] = rc
            report.assumption_checks.extend(ac)
        return report

    return jobs, cost, assemble


def _same_robots(robots: list, scenarios: list) -> dict[int, int]:
    """scenario index -> index of a robot with the same model (:func:`fpc_verify.cache.
    robot_hash`: the file's bytes and the loaded expressions)."""
    from fpc_verify.cache import robot_hash

    by = {}
    for j, r in enumerate(robots):
        by.setdefault(robot_hash(r), j)
    out = {}
    for i, sc in enumerate(scenarios):
        j = by.get(robot_hash(sc.robot))
        if j is not None:
            out[i] = j
    return out


def _merge_checks(global_checks: list, box_checks: list, sc) -> list:
    """The robot's global checks with the box-dependent ones replaced by the scenario's (the
    identities do not depend on the box: same status and evidence; 0 s, as none ran here)."""
    from dataclasses import replace

    from fpc_verify.paper.robot_checks import check_robot

    by = {c.id: c for c in box_checks}
    if not set(by) <= {c.id for c in global_checks}:  # not the expected shape: check it all
        return check_robot(sc.robot, sc.workspace)
    return [by.get(c.id, replace(c, robot=sc.robot.source, seconds=0.0)) for c in global_checks]


def _store(key, mods, done: dict) -> None:
    """Settle and keep the step results of ``done`` (module jobs) as :func:`run_steps` would."""
    results, conclusions = [], []
    for mod in mods:
        results.extend(done[mod.__name__])
        conclusions.extend(mod.CONCLUSION)
    _check_ids(results)
    _RESULTS[key] = (settle_citations(results), conclusions)


def conclusion_status(report: ProofReport) -> str:
    """PROVED when every step used is proved, CITED when some are cited, else the weakest."""
    st = report.by_id()
    used = [st[s].status for s in report.required_steps() if s in st]
    if not report.failures():
        return CITED if CITED in used else PROVED
    return weakest(used) or weakest(s.status for s in report.errors()) or NOT_REFUTED
