#!/usr/bin/env python3
"""Writes this package's meshes: the standard library only, so that anyone can re-make them.

- meshes/base.dae: COLLADA, in millimetres (<unit meter="0.001">), two coloured parts
  (a blue plinth and an orange cap) placed by node transforms, Z_UP.
- meshes/upper_arm.obj + upper_arm.mtl: Wavefront OBJ with a material colour, in metres.
- meshes/forearm.stl: binary STL in millimetres (the URDF scales it by 0.001) with one
  triangle missing, as exported meshes often are: braco warns that it is open and goes on.
"""
import struct
from pathlib import Path

HERE = Path(__file__).resolve().parent
# A unit box's corners and its 12 triangles, counter-clockwise seen from outside.
CORNERS = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
BOX = [(0, 2, 1), (1, 2, 3), (4, 5, 6), (5, 7, 6), (0, 1, 4), (1, 5, 4),
       (2, 6, 3), (3, 6, 7), (0, 4, 2), (2, 4, 6), (1, 3, 5), (3, 7, 5)]


def box(sx, sy, sz, z0=0.0):
    """Corners of a box of sides sx, sy, sz centred on the z axis, from z0 up."""
    return [((x - 0.5) * sx, (y - 0.5) * sy, z0 + z * sz) for x, y, z in CORNERS]


def collada():
    def geometry(gid, pts):
        floats = " ".join(f"{c:g}" for p in pts for c in p)
        idx = " ".join(str(i) for t in BOX for i in t)
        return f"""    <geometry id="{gid}" name="{gid}">
      <mesh>
        <source id="{gid}-pos">
          <float_array id="{gid}-pos-array" count="{3 * len(pts)}">{floats}</float_array>
          <technique_common><accessor source="#{gid}-pos-array" count="{len(pts)}" stride="3">
            <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
          </accessor></technique_common>
        </source>
        <vertices id="{gid}-vtx"><input semantic="POSITION" source="#{gid}-pos"/></vertices>
        <triangles material="{gid}-mat" count="{len(BOX)}">
          <input semantic="VERTEX" source="#{gid}-vtx" offset="0"/>
          <p>{idx}</p>
        </triangles>
      </mesh>
    </geometry>
"""

    def material(name, rgba):
        color = " ".join(f"{c:g}" for c in rgba)
        return (f'    <effect id="{name}-fx"><profile_COMMON><technique sid="common"><lambert>'
                f'<diffuse><color>{color}</color></diffuse></lambert></technique></profile_COMMON></effect>\n',
                f'    <material id="{name}-mat" name="{name}"><instance_effect url="#{name}-fx"/></material>\n')

    plinth, cap = material("plinth", (0.15, 0.35, 0.8, 1)), material("cap", (0.95, 0.5, 0.1, 1))

    def node(gid, translate_mm):
        return f"""      <node id="{gid}-node" name="{gid}">
        <translate>{translate_mm}</translate>
        <instance_geometry url="#{gid}">
          <bind_material><technique_common>
            <instance_material symbol="{gid}-mat" target="#{gid}-mat"/>
          </technique_common></bind_material>
        </instance_geometry>
      </node>
"""

    # Millimetres: the plinth is 200 x 200 x 80 mm, put on the ground by its node (z 0..80);
    # the cap, 120 x 120 x 20 mm, sits on it (z 80..100). In metres: a 0.1 m tall base.
    return f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset>
    <contributor><authoring_tool>make_meshes.py (braco)</authoring_tool></contributor>
    <unit name="millimeter" meter="0.001"/>
    <up_axis>Z_UP</up_axis>
  </asset>
  <library_effects>
{plinth[0]}{cap[0]}  </library_effects>
  <library_materials>
{plinth[1]}{cap[1]}  </library_materials>
  <library_geometries>
{geometry("plinth", box(200, 200, 80, -40))}{geometry("cap", box(120, 120, 20, -10))}  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene" name="scene">
{node("plinth", "0 0 40")}{node("cap", "0 0 90")}    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
"""


def obj():
    pts = box(0.06, 0.06, 0.25)
    lines = ["# upper arm: a 60 x 60 x 250 mm box, in metres", "mtllib upper_arm.mtl", "o upper_arm"]
    lines += [f"v {x:g} {y:g} {z:g}" for x, y, z in pts]
    lines += ["usemtl grey"] + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in BOX]
    mtl = "# upper arm's material\nnewmtl grey\nKd 0.6 0.6 0.65\nd 1.0\n"
    return "\n".join(lines) + "\n", mtl


def stl():
    pts = box(50, 50, 200)  # mm
    tris = BOX[:-1]  # one triangle missing: three open edges
    out = bytearray(b"forearm, millimetres, one triangle missing".ljust(80, b" "))
    out += struct.pack("<I", len(tris))
    for t in tris:
        out += struct.pack("<3f", 0, 0, 0)
        for i in t:
            out += struct.pack("<3f", *pts[i])
        out += b"\0\0"
    return bytes(out)


if __name__ == "__main__":
    meshes = HERE / "meshes"
    meshes.mkdir(exist_ok=True)
    (meshes / "base.dae").write_text(collada())
    o, m = obj()
    (meshes / "upper_arm.obj").write_text(o)
    (meshes / "upper_arm.mtl").write_text(m)
    (meshes / "forearm.stl").write_bytes(stl())
