"""Shared helpers for the emit/controller tests: compile small specs, build C drivers."""

from __future__ import annotations

import shutil
import subprocess
from functools import cache
from pathlib import Path

from stride.compiler.emit import Provenance, write
from stride.compiler.emit.build import Compiled, compile_game
from stride.compiler.ir import (
    BoolDomain,
    Compare,
    Conjunct,
    Const,
    EnumDomain,
    Game,
    Implies,
    IntDomain,
    Var,
    Variable,
)
from stride.compiler.pipeline import load

ROOT = Path(__file__).resolve().parent.parent
TOY = ROOT.parent / "shared" / "benchmarks" / "thesis-specs" / "toy"


def mixed_game() -> Game:
    """A small game with an enumeration, a negative integer range and a boolean."""
    dirs = EnumDomain(("north", "east", "south", "west"))
    variables = (
        Variable("wind", dirs, "env"),
        Variable("gust", BoolDomain(), "env"),
        Variable("heading", dirs, "sys"),
        Variable("trim", IntDomain(-2, 2), "sys"),
    )
    sys_safety = (
        Conjunct(Compare("=", Var("heading", True), Var("wind", True)), label="face the wind"),
        Conjunct(Implies(Var("gust", True), Compare("<", Var("trim", True), Const(0))),
                 label="trim down in gusts"),
        Conjunct(Implies(Compare("=", Var("wind", True), Const("west")),
                         Compare(">=", Var("trim", True), Const(-1))), label="west"),
    )
    env_safety = (
        Conjunct(Implies(Var("gust"), Compare("!=", Var("wind", True), Const("north"))),
                 label="no north gust twice"),
    )
    sys_liveness = (Conjunct(Compare("=", Var("trim"), Const(2)), label="trim up"),)
    env_liveness = (Conjunct(Compare("=", Var("gust"), Const(False)), label="calm"),)
    return Game("mixed", variables, env_safety=env_safety, sys_safety=sys_safety,
                sys_liveness=sys_liveness, env_liveness=env_liveness)


@cache
def compiled(name: str) -> Compiled:
    """A compiled controller: ``mixed`` or a toy spec's stem."""
    if name == "mixed":
        return compile_game(mixed_game(), "mixed", Provenance(source="tests/mixed"))
    game = load(TOY / f"{name}.slugsin")
    return compile_game(game, name, Provenance(source=f"toy/{name}.slugsin"))


def written(name: str, directory: Path) -> Path:
    """Write a compiled controller into ``directory``; its JSON path."""
    c = compiled(name)
    write(c.files, directory)
    return directory / f"{c.tables.name}.json"


def compilers() -> list[str]:
    return [cc for cc in ("gcc", "clang") if shutil.which(cc)]


STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]


def driver_source(name: str, inputs: list[str], outputs: list[str]) -> str:
    """A C program: each stdin line ``v1 v2 ...`` is one step (the first is init); it prints
    ``status o1 o2 ...``."""
    scan = "        if (scanf(\"%ld\", &v) != 1) return 0;\n"
    reads = "".join(f"{scan}        in.{i} = (int32_t)v;\n" for i in inputs) or scan
    prints = "".join(f"            printf(\" %ld\", (long)out.{o});\n" for o in outputs)
    return f"""#include <stdio.h>
#include "{name}.h"
int main(void)
{{
    {name}_ctrl c = {{{name.upper()}_NO_NODE}};
    {name}_inputs in;
    {name}_outputs out;
    long v;
    int first = 1;
    for (;;) {{
{reads}        {name}_status s = first ? {name}_init(&c, &in, &out) : {name}_step(&c, &in, &out);
        if (s == {name.upper()}_OK) first = 0;
        printf("%d", (int)s);
        if (s == {name.upper()}_OK) {{
{prints}        }}
        printf("\\n");
    }}
}}
"""


def build_driver(directory: Path, name: str, idents_in: list[str], idents_out: list[str],
                 cc: str, sanitize: bool = True) -> Path:
    (directory / "driver.c").write_text(driver_source(name, idents_in, idents_out))
    exe = directory / f"driver_{cc}"
    flags = ["-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all"] if sanitize \
        else ["-O2"]
    subprocess.run([cc, *STRICT, *flags, "-I", str(directory), str(directory / "driver.c"),
                    str(directory / f"{name}.c"), "-o", str(exe)], check=True,
                   capture_output=True, text=True)
    return exe


@cache
def sanitizers_link(cc: str) -> bool:
    """Whether ``cc`` can link ASan+UBSan programs here (clang needs its runtime package)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "p.c"
        src.write_text("int main(void) { return 0; }\n")
        proc = subprocess.run([cc, "-fsanitize=address,undefined", str(src), "-o",
                               str(Path(tmp) / "p")], capture_output=True)
        return proc.returncode == 0
