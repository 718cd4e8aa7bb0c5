"""Write the example drawings: an L-shaped bracket as DXF (through ezdxf) and as SVG.

``python examples/drawings/make_bracket.py [--out DIR]`` rewrites ``bracket.dxf``
and ``bracket.svg`` beside this script (what ``bracket.yaml`` and the README
mesh).  The DXF is drawn the way a CAD user leaves it: the outline one
LWPOLYLINE with filleted corners (bulges), the bolt holes CIRCLEs, the slot
loose LINEs and ARCs, a lightening hole an ELLIPSE, each kind on its layer.
Millimetres ($INSUNITS 4).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

HERE = Path(__file__).resolve().parent

#: Outline corners, counter-clockwise, with their fillet radii (0: sharp).
CORNERS = [((0, 0), 0), ((120, 0), 8), ((120, 30), 8), ((45, 30), 10), ((45, 80), 8),
           ((0, 80), 8)]
BOLTS = [((15, 15), 5), ((105, 15), 5), ((22, 65), 6)]
SLOT = (55, 75, 15, 4)                  # x0, x1, y, half width
LIGHTENING = ((22, 42), (8, 0), 0.5)    # centre, major axis, ratio


def filleted(corners):
    """LWPOLYLINE rows (x, y, bulge): each rounded corner becomes two vertices
    joined by a quarter-turn arc (bulge tan(22.5 deg), negative where it turns
    right)."""
    rows = []
    n = len(corners)
    for i, ((x, y), r) in enumerate(corners):
        if r == 0:
            rows.append((x, y, 0.0))
            continue
        (px, py), _ = corners[i - 1]
        (nx, ny), _ = corners[(i + 1) % n]
        din = ((x - px) / math.hypot(x - px, y - py), (y - py) / math.hypot(x - px, y - py))
        dout = ((nx - x) / math.hypot(nx - x, ny - y), (ny - y) / math.hypot(nx - x, ny - y))
        left = din[0] * dout[1] - din[1] * dout[0] > 0
        bulge = math.tan(math.radians(90) / 4) * (1 if left else -1)
        rows.append((x - r * din[0], y - r * din[1], bulge))
        rows.append((x + r * dout[0], y + r * dout[1], 0.0))
    return rows


def write_dxf(path: Path) -> None:
    import ezdxf

    doc = ezdxf.new("R2013", units=4)
    for name, color in (("Outline", 7), ("Bolt holes", 1), ("Slot", 3), ("Lightening", 5)):
        doc.layers.add(name, color=color)
    msp = doc.modelspace()
    msp.add_lwpolyline(filleted(CORNERS), format="xyb", close=True,
                       dxfattribs={"layer": "Outline"})
    for center, r in BOLTS:
        msp.add_circle(center, r, dxfattribs={"layer": "Bolt holes"})
    x0, x1, y, h = SLOT
    slot = {"layer": "Slot"}
    msp.add_line((x0, y - h), (x1, y - h), dxfattribs=slot)
    msp.add_arc((x1, y), h, -90, 90, dxfattribs=slot)
    msp.add_line((x1, y + h), (x0, y + h), dxfattribs=slot)
    msp.add_arc((x0, y), h, 90, 270, dxfattribs=slot)
    center, major, ratio = LIGHTENING
    msp.add_ellipse(center, major_axis=major, ratio=ratio, dxfattribs={"layer": "Lightening"})
    doc.saveas(path)


def write_svg(path: Path) -> None:
    """The same bracket in SVG (y down, so drawn upside down in the file)."""
    def p(x, y):
        return f"{x:g} {80 - y:g}"

    d = []
    rows = filleted(CORNERS)
    d.append(f"M {p(*rows[0][:2])}")
    for (x, y, b), (nx, ny, _) in zip(rows, rows[1:] + rows[:1]):
        if b:   # y flipped: a counter-clockwise arc is clockwise in the file
            r = math.hypot(nx - x, ny - y) / math.sqrt(2)
            d.append(f"A {r:g} {r:g} 0 0 {0 if b > 0 else 1} {p(nx, ny)}")
        else:
            d.append(f"L {p(nx, ny)}")
    d.append("Z")
    x0, x1, y, h = SLOT
    slot = (f"M {p(x0, y - h)} L {p(x1, y - h)} A {h} {h} 0 0 0 {p(x1, y + h)} "
            f"L {p(x0, y + h)} A {h} {h} 0 0 0 {p(x0, y - h)} Z")
    (cx, cy), (a, _), ratio = LIGHTENING
    circles = "\n".join(f'  <circle id="bolt-{i + 1}" cx="{c[0]}" cy="{80 - c[1]}" r="{r}"/>'
                        for i, (c, r) in enumerate(BOLTS))
    path.write_text(f"""\
<svg xmlns="http://www.w3.org/2000/svg" width="120mm" height="80mm" viewBox="0 0 120 80">
  <path id="outline" d="{' '.join(d)}"/>
{circles}
  <path id="slot" d="{slot}"/>
  <ellipse id="lightening" cx="{cx}" cy="{80 - cy}" rx="{a}" ry="{a * ratio:g}"/>
</svg>
""")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=HERE)
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    write_dxf(args.out / "bracket.dxf")
    write_svg(args.out / "bracket.svg")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
