"""scripts/gen_docs.py's check: a rerun elsewhere (last digits, timings) passes, a stale figure or
changed text fails; every block it generates has its begin/end comments in the docs."""

from __future__ import annotations

import importlib.util
import sys

import pytest

from tests.conftest import REPO

_spec = importlib.util.spec_from_file_location("gen_docs", REPO / "scripts" / "gen_docs.py")
gen = importlib.util.module_from_spec(_spec)
sys.modules["gen_docs"] = gen
_spec.loader.exec_module(gen)


@pytest.mark.parametrize("a,b", [("1.234", "1.235"), ("0.1631", "0.1632"), ("4639.6", "4639.7"), ("8.15", "8.16"),
                                 ("1.9227e+06", "1.9228e+06"), ("-62.174", "-62.175"), ("0.575", "0.576"), ("4640", "4641"),
                                 ("122", "122"), ("0.0782", "0.0784")])
def test_last_digit_differences_match(a, b):
    assert gen.numbers_match(a, b) and gen.numbers_match(b, a)


@pytest.mark.parametrize("a,b", [("3314.78", "1664.64"), ("122", "123"), ("82", "120"), ("0.1631", "0.1651"),
                                 ("6.60", "6.70"), ("-4", "4"), ("1e+03", "2e+03"), ("2", "3"), ("0.575", "0.579")])
def test_stale_figures_do_not_match(a, b):
    assert not gen.numbers_match(a, b)


def test_a_rerun_elsewhere_passes_and_a_stale_block_fails():
    doc = ("gains        k_df = 1664.64 V/m, k_vf = 13.387 V/(m/s)\n"
           "docking    peak 111.2 N; 25.392 s simulated in 2.10 s; bound\n"
           "out/gains.toml: ok: 120 of 120 checks pass\n")
    rerun = doc.replace("1664.64", "1664.65").replace("111.2", "111.3").replace("2.10 s", "17.20 s")
    assert gen.differences(doc, rerun) == []
    sim = "docking simulation: 2.47 x real time (simulated / wall time), 3.3 x per CPU second\n"
    assert gen.differences(sim, sim.replace("2.47", "1.7").replace("3.3", "4.45")) == []
    assert gen.differences(doc, doc.replace("1664.64", "3314.78"))                    # a stale number
    assert gen.differences(doc, doc.replace("120 of 120", "122 of 122"))              # a count
    assert gen.differences(doc, doc.replace("checks pass", "checks passed"))          # the text
    assert gen.differences(doc, doc + "a new line\n")                                 # a line more
    assert gen.differences(doc, doc.replace("V/m,", "V/m;"))


def test_write_replaces_only_the_generated_blocks():
    text = ("prose before\n" + gen.BEGIN.format("a") + "\nold\n" + gen.END.format("a") + "\nprose between\n"
            + gen.BEGIN.format("b") + "\nkept\n" + gen.END.format("b") + "\nprose after\n")
    new = gen.replace_blocks(text, {"a": "new\nlines\n"})
    assert gen.blocks(new) == {"a": "new\nlines\n", "b": "kept\n"}
    assert new.replace("new\nlines\n", "old\n") == text


@pytest.mark.parametrize("page,names", [("status.md", gen.STATUS_BLOCKS), ("commands.md", gen.COMMAND_BLOCKS)])
def test_every_generated_block_has_its_place(page, names):
    found = gen.blocks((REPO / "docs" / page).read_text(encoding="utf-8"))
    assert set(found) == set(names), (page, sorted(found), sorted(names))
    assert all(found[n].strip() for n in names), "a block is empty: run python scripts/gen_docs.py --write"
