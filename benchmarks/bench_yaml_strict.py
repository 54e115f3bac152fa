"""Benchmark: the strict YAML reader's refusals cost no more than reading a normal spec.

Three refusals, each timed against a baseline measured in the same run:
- the alias bomb (9 levels of 9 aliases), refused and then expanded with a node bound,
  against reading the shipped planar-thesis.yaml with the same reader (target: 2 s);
- the 50 MB spec refused by the size limit, against reading the shipped
  planar-thesis.yaml with the same reader, and against what the limit avoids:
  parsing the 50 MB text (target: under 2 s);
- error messages of huge values (a 10^6 list, a 10^7 string, a 5001-digit integer, a
  10^5 dict), cut before formatting, against formatting them whole with repr and then
  cutting (target: under 1 s).

    .venv/bin/python benchmarks/bench_yaml_strict.py
"""

from __future__ import annotations

import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import best  # noqa: E402  (benchmarks/timing.py)

from contacts import yaml_strict
from contacts.errors import InputError, SpecError, short
from contacts.yaml_strict import loads

ROOT = Path(__file__).resolve().parents[1]
BOMB = "a: &a [1,1,1,1,1,1,1,1,1]\n" + "".join(
    f"{c}: &{c} [*{p},*{p},*{p},*{p},*{p},*{p},*{p},*{p},*{p}]\n"
    for p, c in zip("abcdefgh", "bcdefghi", strict=True))



def _best(fn, repeat: int = 5) -> float:
    return best(fn, repeat)


def _refused(fn: Callable[[], object]) -> Callable[[], None]:
    """``fn`` wrapped to expect its SpecError."""
    def run() -> None:
        try:
            fn()
        except SpecError:
            return
        raise AssertionError("not refused")
    return run


def _bomb() -> None:
    _refused(lambda: loads(BOMB))()
    _refused(lambda: loads(BOMB, aliases=True, max_nodes=100_000))()


def _cut_messages(values: list) -> None:
    """The short form and the error message of every value, as the reader writes them."""
    for v in values:
        short(v)
        str(InputError("f", v, "r"))


def _whole_messages(values: list) -> None:
    """The naive message: each value formatted whole, then cut."""
    for v in values:
        repr(v)[:60]


def main() -> None:
    spec_text = (ROOT / "configs" / "planar-thesis.yaml").read_text(encoding="utf-8")
    t_bomb = _best(_bomb)
    t_spec = _best(lambda: loads(spec_text))
    print(f"alias bomb ({len(BOMB)} bytes) refused, then expanded to its bound: {t_bomb * 1e3:.3f} ms"
          f" = {t_bomb / t_spec:.1f} x reading planar-thesis.yaml ({len(spec_text)} bytes, "
          f"{t_spec * 1e3:.3f} ms); {t_bomb / 2:.1e} x the 2 s target")

    with tempfile.TemporaryDirectory(prefix="bench-yaml-") as d:
        big = Path(d) / "big.yaml"
        with big.open("w") as fh:
            fh.write("kind: planar\n")
            for _ in range(50):
                fh.write("#" + "x" * 999_999 + "\n")
        t_big = _best(_refused(lambda: yaml_strict.load_file(big)))
        t_spec = _best(lambda: yaml_strict.load_file(ROOT / "configs" / "planar-thesis.yaml"))
        t_parse = _best(lambda: yaml.load(big.read_text(encoding="utf-8"), Loader=yaml_strict.Loader),
                        repeat=1)
    print(f"50 MB spec refused by the size limit: {t_big * 1e3:.3f} ms = {t_big / t_spec:.2f} x "
          f"reading planar-thesis.yaml ({t_spec * 1e3:.3f} ms) = {t_big / t_parse:.1e} x parsing "
          f"the 50 MB ({t_parse:.2f} s); {t_big / 2:.1e} x the 2 s target")

    sys.set_int_max_str_digits(0)  # the baseline formats the 5001-digit integer whole
    values = [list(range(10 ** 6)), "x" * 10 ** 7, 10 ** 5000, {i: i for i in range(10 ** 5)},
              [[[[[[1]]]]]]]
    t_short = _best(lambda: _cut_messages(values))
    t_repr = _best(lambda: _whole_messages(values))
    print(f"messages of 5 huge values cut before formatting: {t_short * 1e3:.3f} ms = "
          f"{t_short / t_repr:.1e} x formatting them whole, then cutting ({t_repr * 1e3:.1f} ms); "
          f"{t_short:.1e} x the 1 s target")
    print(f"(load average {os.getloadavg()[0]:.2f})")


if __name__ == "__main__":
    main()
