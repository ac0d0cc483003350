#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz targets (fuzz/corpus/<target>/), deterministically.

design_file: the examples' design files as TOML (first byte 0) and as JSON (first byte 1), and
hostile variants (NaN/inf/1e308 entries, empty and ragged matrices, wrong kinds, duplicate keys).
urdf: the shared robots (crates/luenberger-robot/tests/data/robots) and malformed variants.
Numeric targets: pseudo-random byte strings (the targets decode them with `arbitrary`).
Run from anywhere: python3 fuzz/seeds.py
"""
import json
import pathlib
import random
import tomllib

ROOT = pathlib.Path(__file__).resolve().parent.parent
CORPUS = ROOT / "fuzz" / "corpus"


def write(target, name, data):
    d = CORPUS / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data)


def design_files():
    for path in sorted((ROOT / "examples").glob("*.toml")):
        text = path.read_text()
        write("design_file", f"{path.stem}.toml", b"\0" + text.encode())
        as_json = json.dumps(tomllib.loads(text), indent=1)
        write("design_file", f"{path.stem}.json", b"\1" + as_json.encode())
    base = '[model]\nkind = "matrices"\nA = [[0.0, 1.0], [0.0, 0.0]]\nB = [[0.0], [1.0]]\nC = [[1.0, 0.0]]\n'
    variants = {
        "nan_entry": base.replace("1.0]]\nC", "nan]]\nC"),
        "inf_entry": base.replace("[0.0, 1.0]", "[0.0, inf]"),
        "huge_entry": base.replace("[0.0, 1.0]", "[0.0, 1e308]"),
        "e155": base.replace("[0.0, 1.0]", "[1e155, 1e155]"),
        "ragged": base.replace("[0.0, 0.0]]", "[0.0]]"),
        "empty_a": base.replace("A = [[0.0, 1.0], [0.0, 0.0]]", "A = []"),
        "discrete_ts0": base + 'domain = "discrete"\nts = 0.0\n',
        "discrete_with_discretize": base + 'domain = "discrete"\nts = 0.1\n[discretize]\nts = 0.5\nmethod = "tustin"\n',
        "discretize_huge_ts": base + "[discretize]\nts = 1e300\n",
        "unknown_kind": base.replace('"matrices"', '"nope"'),
        "duplicate_key": base + "C = [[1.0, 0.0]]\n",
        "observer_poles": base + "[observer]\npoles = [-1.0, -2.0]\n",
        "observer_complex": base + '[observer]\npoles = ["-1+2j", "-1-2j"]\n',
        "observer_unpaired": base + '[observer]\npoles = ["-1+2j", -3.0]\n',
        "observer_empty": base + "[observer]\npoles = []\n",
        "controller_nan": base + '[controller]\npoles = ["nan", -1.0]\n',
        "second_order_indefinite": '[model]\nkind = "second_order"\nM0 = [[1.0, 2.0], [2.0, 1.0]]\nD0 = [[0.1, 0.0], [0.0, 0.1]]\n',
        "second_order_nonsym": '[model]\nkind = "second_order"\nM0 = [[1.0, 0.5], [0.0, 1.0]]\nD0 = [[0.1, 0.0], [0.0, 0.1]]\n',
        "joints_mismatch": '[model]\nkind = "joints"\nd = [1.0, 1.0]\nb = [5.0]\n',
        "joints_huge": '[model]\nkind = "joints"\nd = [1e200]\nb = [1e200]\n[discretize]\nts = 1e200\nmethod = "euler"\n',
        "header_comment": base + "[observer]  # comment\npoles = [-1.0, -2.0]\n",
        "syntax_error": base + "[observer\n",
        "no_model": 'name = "x"\n',
    }
    for name, text in variants.items():
        write("design_file", f"{name}.toml", b"\0" + text.encode())
    write("design_file", "json_second_key.json", b"\1" + b'{"model": {"kind": "matrices", "A": [[0]], "B": [[1]], "C": [[1]], "A": [[1]]}}')


def urdfs():
    robots = ROOT / "crates" / "luenberger-robot" / "tests" / "data" / "robots"
    texts = {}
    for path in sorted(robots.glob("*.urdf")):
        texts[path.stem] = path.read_text()
        write("urdf", path.name, texts[path.stem].encode())
    dp = texts["double_pendulum"]
    variants = {
        "truncated": dp[: len(dp) // 2],
        "nan_mass": dp.replace('mass value="', 'mass value="nan', 1),
        "zero_mass": dp.replace('<mass value="', '<mass value="0" x="', 1),
        "huge_inertia": dp.replace('ixx="', 'ixx="1e308', 1),
        "zero_axis": dp.replace('<axis xyz="', '<axis xyz="0 0 0" x="', 1),
        "loop": dp.replace("</robot>", '<joint name="loop" type="revolute"><parent link="link2"/><child link="base_link"/><axis xyz="0 0 1"/></joint></robot>'),
        "no_joints": '<robot name="r"><link name="a"/></robot>',
        "empty": "",
        "not_xml": "<robot",
    }
    for name, text in variants.items():
        write("urdf", f"{name}.urdf", text.encode())


def numeric():
    rng = random.Random(15)
    for target in ["place", "observer_gain", "observability", "discretize", "linearize"]:
        for k in range(30):
            n = rng.choice([8, 16, 32, 64, 128, 256])
            write(target, f"seed_{k:02}", bytes(rng.randrange(256) for _ in range(n)))


if __name__ == "__main__":
    design_files()
    urdfs()
    numeric()
