"""The streaming engine (jaccli.batch: chunks, Layout, drive) and the writers (jaccli.streams).

The commands' streams are tested through the CLI in test_batch.py, test_ik.py, test_euler.py
and test_draw.py; here: row layouts of several blocks (q then q-dot), which no command reads
yet, checked against the Jacobian computed directly, and the bad-line policy on its own.
"""

from __future__ import annotations

import io
import json
import math

import numpy as np
import pytest

from jaccli import batch, kinematics, streams
from jaccli.errors import InputError
from jaccli.output import TWIST_ROWS, Field, Result
from jaccli.robotfile import load


@pytest.fixture(scope="module")
def chain():
    return load("planar-3r")  # revolute joints only: --deg converts every entry


def _read(chain, text: bytes, blocks=("q", "qdot"), deg=False):
    layout = batch.Layout(chain, blocks)
    out = list(batch.read_configurations(io.BytesIO(text), chain, deg, layout=layout))
    lines = np.concatenate([c[0] for c in out]) if out else np.zeros(0, int)
    rows = np.concatenate([c[1] for c in out]) if out else np.zeros((0, layout.width))
    return lines, rows, [b for c in out for b in c[2]]


def test_layout_columns_and_split(chain):
    layout = batch.Layout(chain, ("q", "qdot", "qddot"))
    assert layout.width == 9
    assert layout.columns == ["q1", "q2", "q3", "q1_qdot", "q2_qdot", "q3_qdot", "q1_qddot", "q2_qddot", "q3_qddot"]
    X = np.arange(18.0).reshape(2, 9)
    Q, _, Qdd = layout.split(X)
    assert Q.tolist() == [[0, 1, 2], [9, 10, 11]] and Qdd.tolist() == [[6, 7, 8], [15, 16, 17]]
    assert list(layout.named(X)) == ["q", "qdot", "qddot"]
    assert batch.Layout(chain).columns == chain.variables


def test_every_way_of_writing_a_line_of_two_blocks(chain):
    want = [0.1, 0.2, 0.3, 1.0, -2.0, 0.5]
    text = (b"q1,q2,q3,q1_qdot,q2_qdot,q3_qdot\n"  # the csv header is skipped
            b"0.1, 0.2, 0.3, 1, -2, 0.5\n"
            b"0.1 0.2 0.3 1 -2 0.5  # comment\n"
            b'[0.1, 0.2, 0.3, 1, -2, "1/2"]\n'
            b'{"qdot": [1, -2, 0.5], "q": [0.1, 0.2, "0.6/2"]}\n')
    lines, rows, bad = _read(chain, text)
    assert bad == [] and lines.tolist() == [2, 3, 4, 5]
    np.testing.assert_allclose(rows, [want] * 4, rtol=0, atol=1e-15)


def test_degrees_convert_every_block(chain):
    fast = _read(chain, b"30,60,90,180,-90,45\n", deg=True)[1]
    slow = _read(chain, b"30,60,90,180,-90,45  # by line\n", deg=True)[1]
    named = _read(chain, b'{"q": [30, 60, 90], "qdot": [180, -90, "45"]}\n', deg=True)[1]
    want = [math.radians(v) for v in (30, 60, 90, 180, -90, 45)]
    for rows in (fast, slow, named):
        np.testing.assert_allclose(rows[0], want, rtol=1e-15)


def test_bad_lines_of_two_blocks_are_named(chain):
    text = (b"0.1,0.2,0.3\n"
            b'{"q": [0.1, 0.2, 0.3]}\n'
            b'{"q": [0.1, 0.2], "qdot": [1, 2, 3]}\n'
            b"0.1,0.2,0.3,1,2,nope\n"
            b"0.1,0.2,0.3,1,2,3\n")
    lines, rows, bad = _read(chain, text)
    assert lines.tolist() == [5] and rows.tolist() == [[0.1, 0.2, 0.3, 1, 2, 3]]
    assert [b[0] for b in bad] == [1, 2, 3, 4]
    assert bad[0][1] == "line 1: expected 6 values (q, qdot: 3 each), got 3"
    assert bad[1][1] == "line 2: expected a JSON array, or an object with 'q', 'qdot'"
    assert bad[2][1] == "line 3: 'q' must be a list of 3 values"
    assert bad[3][1].startswith("line 4: qdot:")


def _velocity(chain):
    """A per-line command in a few lines: q and q-dot in, the twist J(q) q-dot out."""

    def compute(Q, Qdot):
        V = np.einsum("kij,kj->ki", kinematics.jacobian(chain, Q), Qdot)
        return Result({"V": V}, show=[Field("V", "twist", "V", [""], TWIST_ROWS)])

    return compute


class _NoProgress:
    def update(self, **kw):
        pass

    def close(self):
        pass


def test_a_per_line_command_of_q_and_qdot(chain, tmp_path):
    rng = np.random.default_rng(3)
    X = rng.uniform(-2, 2, (50, 6))
    path = tmp_path / "q_qdot.csv"
    path.write_text("".join(",".join(map(repr, x.tolist())) + "\n" for x in X))
    layout = batch.Layout(chain, ("q", "qdot"))
    out, errors = io.StringIO(), []
    status = batch.run(chain, str(path), False, _velocity(chain), "json", out=out, err=errors.append,
                       layout=layout, progress=_NoProgress())
    assert status == 0 and errors == []
    docs = [json.loads(line) for line in out.getvalue().splitlines()]
    assert len(docs) == 50 and list(docs[0]) == ["robot", "joints", "q", "qdot", "V"]
    for d, x in zip(docs, X):
        J = kinematics.jacobian(chain, x[None, :3])[0]  # (6, 3), computed here on its own
        assert d["q"] == x[:3].tolist() and d["qdot"] == x[3:].tolist()
        np.testing.assert_allclose(d["V"], J @ x[3:], rtol=1e-12, atol=1e-12)
    csv = io.StringIO()
    assert batch.run(chain, str(path), False, _velocity(chain), "csv", out=csv, err=errors.append,
                     layout=layout, progress=_NoProgress()) == 0
    head, *rows = csv.getvalue().splitlines()
    assert head == "q1,q2,q3,q1_qdot,q2_qdot,q3_qdot,V_vx,V_vy,V_vz,V_wx,V_wy,V_wz"
    table = np.array([list(map(float, r.split(","))) for r in rows])
    assert np.array_equal(table[:, :6], X)
    assert np.array_equal(table[:, 6:], np.array([d["V"] for d in docs]))  # the same numbers as JSON


def test_drive_stops_at_a_bad_line_after_the_lines_before_it():
    chunks = [(np.array([1, 2]), np.array([[1.0], [2.0]]), []),
              (np.array([3, 5]), np.array([[3.0], [5.0]]), [(4, "line 4: bad")]),
              (np.array([6]), np.array([[6.0]]), [])]
    written = []

    def write(result, rows, lines):
        written.append((result, lines.tolist()))

    with pytest.raises(InputError, match="^line 4: bad$"):
        batch.drive(iter(chunks), lambda rows: rows.sum(), write)
    assert [w[1] for w in written] == [[1, 2], [3]] and written[1][0] == 3.0
    written.clear()
    errors = []
    assert batch.drive(iter(chunks), lambda rows: rows.sum(), write, keep_going=True, err=errors.append) == 1
    assert [w[1] for w in written] == [[1, 2], [3, 5], [6]] and errors == ["Error: line 4: bad (skipped)"]


def test_drive_finds_the_rows_a_computation_refuses():
    def compute(rows):
        if (rows < 0).any():
            raise InputError("negative")
        return rows.sum()

    chunks = [(np.array([1, 2, 3]), np.array([[1.0], [-2.0], [3.0]]), [])]
    written, errors = [], []
    skipped = batch.drive(iter(chunks), compute, lambda r, rows, lines: written.append((r, lines.tolist())),
                          keep_going=True, err=errors.append)
    assert skipped == 1 and written == [(4.0, [1, 3])] and errors == ["Error: line 2: negative (skipped)"]
    with pytest.raises(InputError, match="negative"):  # not refined: the error ends the run
        batch.drive(iter(chunks), compute, lambda *a: None, refine=False)


def test_objects_and_rows_writers():
    out = io.StringIO()
    w = streams.JsonObjectsWriter(out, 6, lambda result, rows, lines: [{"line": int(n), "x": r} for n, r in
                                                                       zip(lines, rows)], ensure_ascii=False)
    w.write(None, np.array([[0.5], [np.nan]]), np.array([1, 2]))
    assert out.getvalue() == '{"line": 1, "x": [0.5]}\n{"line": 2, "x": [null]}\n' and w.count == 2
    out = io.StringIO()
    w = streams.CsvRowsWriter(["a", "b"], out, 6, lambda result, rows, lines: "".join(f"{r},{r}\n" for r in rows))
    assert out.getvalue() == "a,b\n"  # the header at once, before any row
    w.write(None, [1, 2], [1, 2])
    assert out.getvalue() == "a,b\n1,1\n2,2\n"
