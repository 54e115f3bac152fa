"""The fault corpus (tests/corpus, written by tests/corpus/generate.py), run in-process.

Every case ends in exit 0 with a complete output, or exit 2 with one line on
stderr naming the expected field; never a traceback, never a NaN or an infinity in
what was written, never a partial or mixed folder.  Each case's time against its 10 s
target is measured by benchmarks/bench_corpus.py, not here (a loaded machine is no failure).
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest
import yaml

from planner.cli import main

HERE = Path(__file__).resolve().parent
CORPUS = HERE / "corpus"
CASES = yaml.safe_load((CORPUS / "cases.yaml").read_text(encoding="utf-8"))
API_CASES = yaml.safe_load((CORPUS / "api_cases.yaml").read_text(encoding="utf-8"))
# an unquoted YAML or plain-text NaN/infinity (a quoted '-.inf' is a string sentinel)
NON_FINITE = re.compile(r"(?<![\w.'\"])[-+]?\.(nan|inf|NaN|Inf)\b(?!['\"])"
                        r"|(?<![\w.'\"])[-+]?(nan|inf)(?![\w'\"])")
DAMAGE = {  # name: report.yaml text from the good text
    "non_utf8": lambda t: b"\xff\xfe" + t.encode(),
    "spec_list": lambda t: re.sub(r"(?ms)^spec:\n(  .*?\n)+", "spec: [1, 2]\n", t, count=1),
    "strategy_list": lambda t: re.sub(r"(?ms)^strategy:\n(  .*?\n)+", "strategy: [1]\n", t, count=1),
    "steps_int": lambda t: re.sub(r"(?ms)^strategy:\n(  .*?\n)+", "strategy:\n  exists: true\n"
                                  "  steps: 5\n", t, count=1),
    "no_ic_config": lambda t: re.sub(r"(?m)^  configuration: '3'\n", "", t, count=1),
    "not_a_report": lambda t: "kind: planar\n",
    "alias_bomb": lambda t: "a: &a [1,1,1,1,1,1,1,1,1]\n" + "".join(
        f"{c}: &{c} [*{p},*{p},*{p},*{p},*{p},*{p},*{p},*{p},*{p}]\n"
        for p, c in zip("abcdefgh", "bcdefghi", strict=True)) + "command: plan\n",
    "empty": lambda t: "",
    "wrench_nan": lambda t: re.sub(r"(?m)^(\s+alpha: ).*$", r"\1.nan", t, count=1),
    "spec_bad_mu": lambda t: re.sub(r"(?m)^  mu: .*$", "  mu: -3", t, count=1),
    "steps_str_items": lambda t: re.sub(r"(?ms)^strategy:\n(  .*?\n)+", "strategy:\n  steps: [a, b]\n",
                                        t, count=1),
    "options_list": lambda t: re.sub(r"(?ms)^options:\n(  .*?\n)+", "options: [1]\n", t, count=1),
    "truncated": lambda t: t[: len(t) // 3],
    # whole lines: still valid YAML, so only the integrity mark tells (issue 22, item 14)
    "half_lines": lambda t: t[: t.index("\n", len(t) // 2) + 1],
    "unmarked": lambda t: re.sub(r"(?m)^integrity: .*\n\Z", "", t),
    "edited_unmarked": lambda t: re.sub(r"(?m)^(\s+alpha: ).*$", r"\g<1>0.25", t, count=1),
}
# Damage that a reader must see through the integrity mark alone; the other damage is
# written as edited on purpose ('integrity: edited'), so that the field-by-field
# validation behind the mark is what those cases test.
RAW_DAMAGE = {"non_utf8", "truncated", "half_lines", "unmarked", "edited_unmarked"}


def _damaged(name: str, text: str) -> bytes:
    new = DAMAGE[name](text)
    if name not in RAW_DAMAGE:
        new = re.sub(r"(?m)^integrity: .*\n\Z", "", new) + "integrity: edited\n"
    return new if isinstance(new, bytes) else new.encode()


def make_sources(base: Path) -> Path:
    """The reports and the oversized spec the cases refer to, written into ``base``
    (shared with benchmarks/bench_corpus.py)."""
    for kind in ("planar", "spatial"):
        # the 3-D source follows a searched path (--start thesis), which check can follow
        extra = ["--start", "thesis", "--formulation", "thesis"] if kind == "spatial" else []
        assert main(["plan", str(CORPUS / "specs" / f"{kind}_ok.yaml"), "--out",
                     str(base / kind), "--quiet", "--no-figures", *extra]) == 0
    big = base / "big50.yaml"
    with big.open("w") as fh:
        fh.write("kind: planar\n")
        for _ in range(50):
            fh.write("#" + "x" * 999_999 + "\n")
    return base


@pytest.fixture(scope="session")
def sources(tmp_path_factory):
    return make_sources(tmp_path_factory.mktemp("corpus_src"))


def _folder_state(p: Path) -> dict:
    return {f.name: (f.read_bytes(), f.stat().st_mode) for f in sorted(p.iterdir())} if p.is_dir() \
        else {}


def _out(tmp: Path, src: Path, ctx: dict, arg: str) -> str:
    ctx["out"] = tmp / "out"
    return str(ctx["out"])


def _out_after_kill(tmp: Path, src: Path, ctx: dict, arg: str) -> str:
    """{out}, beside the staging folder a SIGKILLed run left (issue 22, item 10): the run
    reclaims it, which the test's no-leftovers check sees."""
    (tmp / ".out.staging-killed").mkdir()
    (tmp / ".out.staging-killed" / "report.yaml").write_text("half\n")
    return _out(tmp, src, ctx, arg)


def _report(tmp: Path, src: Path, ctx: dict, arg: str) -> str:
    dest = tmp / "rep"
    shutil.copytree(src / arg[1:-1].split("_")[0], dest)
    ctx["report"] = dest
    ctx["watch"].append(dest)  # a refused run leaves the report as it was
    return str(dest)


def _report_after_kill(tmp: Path, src: Path, ctx: dict, arg: str) -> str:
    path = _report(tmp, src, ctx, "{planar_report}")
    (tmp / ".rep.staging-killed").mkdir()
    return path


def _damaged_report(tmp: Path, src: Path, ctx: dict, arg: str) -> str:
    dest = tmp / "rep"
    kind, name = arg[1:-1].split(":")
    shutil.copytree(src / ("spatial" if kind == "damaged3" else "planar"), dest)
    text = (dest / "report.yaml").read_text(encoding="utf-8")
    (dest / "report.yaml").write_bytes(_damaged(name, text))
    ctx["watch"].append(dest)
    return str(dest)


def _file(tmp: Path, name: str, data: bytes) -> str:
    p = tmp / name
    p.write_bytes(data)
    return str(p)


def _foreign(tmp: Path, src: Path, ctx: dict, arg: str) -> str:
    p = tmp / "foreign"
    p.mkdir()
    (p / "my-spec.yaml").write_text("kind: planar\n")
    ctx["watch"].append(p)
    return str(p)


def _stale(tmp: Path, src: Path, ctx: dict, arg: str) -> str:
    p = tmp / "stale"
    p.mkdir()
    for n in ("report.yaml", "simulation.yaml", "certification.yaml", "old.png"):
        (p / n).write_text("from an earlier, different run\n")
    ctx["out"] = p
    return str(p)


def _symlink(tmp: Path, src: Path, ctx: dict, arg: str) -> str:
    target = tmp / "target"
    target.mkdir()
    (target / "report.yaml").write_text("kept\n")
    (tmp / "link").symlink_to(target)
    ctx["watch"].append(target)
    return str(tmp / "link")


def _report_link(tmp: Path, src: Path, ctx: dict, arg: str) -> str:
    shutil.copytree(src / "planar", tmp / "rep")
    (tmp / "link").symlink_to(tmp / "rep")
    ctx["report"] = tmp / "rep"
    return str(tmp / "link")


def _out_empty(tmp: Path, src: Path, ctx: dict, arg: str) -> str:
    (tmp / "empty").mkdir()
    return str(tmp / "empty")


def _garbage_scheduler(tmp: Path, src: Path, ctx: dict, arg: str) -> str:
    """A loopback listener that answers anything with HTTP (issue 22, item 2)."""
    import socket
    import threading

    srv = socket.create_server(("127.0.0.1", 0))
    ctx["close"].append(srv.close)

    def serve() -> None:
        try:
            while True:
                conn, _ = srv.accept()
                conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n" * 64)
                conn.close()
        except OSError:  # closed at the end of the case
            return

    threading.Thread(target=serve, daemon=True).start()
    return f"tcp://127.0.0.1:{srv.getsockname()[1]}"


PLACEHOLDERS = {
    "{out}": _out, "{out_after_kill}": _out_after_kill,
    "{planar_report}": _report, "{spatial_report}": _report,
    "{planar_report_after_kill}": _report_after_kill,
    "{big50}": lambda tmp, src, ctx, arg: str(src / "big50.yaml"),
    "{nonutf8}": lambda tmp, src, ctx, arg: _file(tmp, "bad.yaml", b"kind: planar\nname: \xff\xfe\n"),
    "{file}": lambda tmp, src, ctx, arg: _file(tmp, "afile", b"x"),
    "{foreign}": _foreign, "{stale}": _stale, "{symlink}": _symlink,
    "{report_link}": _report_link, "{out_empty}": _out_empty,
    "{garbage_scheduler}": _garbage_scheduler,
}


def _prepare(argv: list[str], tmp: Path, src: Path) -> tuple[list[str], dict]:
    ctx: dict = {"watch": [], "close": []}
    out = []
    for a in argv:
        if a.startswith("{spec:"):
            a = str(CORPUS / "specs" / f"{a[6:-1]}.yaml")
        elif a.startswith(("{damaged:", "{damaged3:")):
            a = _damaged_report(tmp, src, ctx, a)
        elif a in PLACEHOLDERS:
            a = PLACEHOLDERS[a](tmp, src, ctx, a)
        out.append(a)
    return out, ctx


@pytest.mark.parametrize("case", CASES, ids=[c["id"] for c in CASES])
def test_case(case, sources, tmp_path, capsys):
    argv, ctx = _prepare(case["argv"], tmp_path, sources)
    before = {str(p): _folder_state(p) for p in ctx["watch"]}
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse
        rc = exc.code
    finally:
        for close in ctx["close"]:
            close()
    cap = capsys.readouterr()
    assert "Traceback" not in cap.err and "Traceback" not in cap.out
    expect = case.get("expect", 2)
    if expect == "0or2":
        assert rc in (0, 2), (rc, cap.err)
        expect = rc
    if expect == "0or3":  # 3: no working strategy / not certified, said in the report
        assert rc in (0, 3), (rc, cap.err)
        expect = "0or3"
    if expect == 2:
        assert rc == 2, f"rc {rc}; stderr {cap.err!r}"
        lines = cap.err.strip().splitlines()
        assert len(lines) == 1, cap.err
        field = case.get("field")
        if field == "argparse" or field is None:
            assert lines[0].startswith("chamferless") and "error:" in lines[0], lines[0]
        else:
            assert lines[0].startswith(f"chamferless: error: {field}"), lines[0]
        assert len(lines[0]) < 600, lines[0]
        if "out" in ctx:
            assert not ctx["out"].exists()
            assert not Path(f"{ctx['out']}.partial").exists()  # a refused sweep's (issue 22, 3)
        for p in ctx["watch"]:
            assert _folder_state(p) == before[str(p)], f"{p} was changed by a failed run"
    else:
        assert rc in ((0, 3) if expect == "0or3" else (0,)), f"rc {rc}; stderr {cap.err!r}"
        assert not NON_FINITE.search(cap.out), cap.out
        folder = ctx.get("out") or ctx.get("report")
        for name in case.get("files", []):
            assert (ctx["out"] / name).is_file(), name
        for name in case.get("report_files", []):
            assert (ctx["report"] / name).is_file(), name
        for name in case.get("absent", []):
            assert not (ctx["out"] / name).exists(), name
        if folder is not None:
            for f in folder.glob("*.yaml"):
                text = f.read_text(encoding="utf-8")
                assert not NON_FINITE.search(text), (f.name, NON_FINITE.search(text).group(0))
    leftovers = [p.name for p in tmp_path.iterdir() if p.name.startswith(".")]
    assert leftovers == [], leftovers


@pytest.mark.parametrize("case", API_CASES, ids=[c["id"] for c in API_CASES])
def test_api_case(case, sources, tmp_path):
    """A bad argument to planner.api raises a typed one-line error naming the argument,
    never SystemExit, and leaves any report it was given as it was."""
    from contacts.errors import InputError
    from planner import api

    args, ctx = _prepare([a for a in case["args"] if a is not None], tmp_path, sources)
    if None in case["args"]:
        args = [None]
    before = {str(p): _folder_state(p) for p in ctx["watch"]}
    with pytest.raises(InputError) as info:
        getattr(api, case["api"])(*args, **case["kwargs"])
    msg = str(info.value)
    assert msg.startswith(f"{case['field']}: ") and "\n" not in msg and len(msg) < 600, msg
    for p in ctx["watch"]:
        assert _folder_state(p) == before[str(p)], f"{p} was changed by a refused call"


def test_corpus_size():
    kinds = {"planar": 0, "spatial": 0}
    for c in CASES:
        for a in c["argv"]:
            for k in kinds:
                if a.startswith("{spec:" + k) or a.startswith(f"{{{k}_"):
                    kinds[k] += 1
    assert len(CASES) >= 300 and len(API_CASES) >= 10
    assert min(kinds.values()) >= 50, kinds


def test_planar_mu_zero_is_small(tmp_path, capsys):
    """mu = 0 used to bisect configuration 5 to the depth limit (4000 states, 20 s, 10 MB);
    the thesis formulation's discretisation is where that happened.  Its time is measured
    by benchmarks/bench_corpus.py."""
    out = tmp_path / "out"
    assert main(["plan", str(CORPUS / "specs" / "ok_planar_mu_0.yaml"), "--out", str(out),
                 "--quiet", "--no-figures", "--formulation", "thesis"]) == 0
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    rep = yaml.load((out / "report.yaml").read_text(encoding="utf-8"), Loader=loader)
    assert rep["candidate_paths"][0]["states"] < 700
    assert (out / "report.yaml").stat().st_size < 1_300_000
    # the default (exact) formulation's report at mu = 0 is a few kilobytes
    out2 = tmp_path / "exact"
    assert main(["plan", str(CORPUS / "specs" / "ok_planar_mu_0.yaml"), "--out", str(out2),
                 "--quiet", "--no-figures"]) == 0
    assert (out2 / "report.yaml").stat().st_size < 100_000
