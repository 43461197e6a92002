// A 3D laboratory basin: a few cuboid ice blocks floating under an ice sheet,
// every block tet-meshed on its own for the 3D DEM (rigid blocks). Blocks do
// not touch each other or the sheet (gaps of a few millimetres), so there are
// no shared faces and no bonds; the basin walls and floor are analytic planes
// of the scene, not meshed. Units: metres.
//
// Coordinates: x, y horizontal, z up; z = 0 is the underside of the sheet,
// the rubble is in 0 <= x <= L, 0 <= y <= W, -D <= z <= 0.
//
// Physical groups (docs/meshing.md):
//   block:ice       the blocks (one body each)
//   block:sheet     the ice sheet (one body)
//   boundary:top    top face of the sheet
SetFactory("OpenCASCADE");
lc = DefineNumber[0.04, Name "Parameters/element size [m]"];
L = 1.2; W = 0.6; D = 0.25; ts = 0.04;
a = 0.20; b = 0.10; c = 0.04; // block length, width, thickness
Mesh.MeshSizeMax = lc;

sheet = newv; Box(sheet) = {0, 0, 0, L, W, ts};

// Blocks: {x, y, z of the centre, rotation about z, rotation about x} [m, rad].
data[] = {
  0.20, 0.15, -0.05, 0.0, 0.0,
  0.45, 0.15, -0.05, 0.3, 0.0,
  0.75, 0.18, -0.06, -0.2, 0.4,
  1.00, 0.15, -0.05, 1.2, 0.0,
  0.20, 0.42, -0.07, 0.8, -0.5,
  0.50, 0.45, -0.05, 0.0, 0.2,
  0.80, 0.45, -0.05, 1.57, 0.0,
  1.02, 0.45, -0.10, 0.5, 1.2,
  0.55, 0.30, -0.16, 0.1, 0.0
};
blocks[] = {};
For i In {0 : #data[] / 5 - 1}
  cx = data[5 * i]; cy = data[5 * i + 1]; cz = data[5 * i + 2];
  v = newv; Box(v) = {cx - a / 2, cy - b / 2, cz - c / 2, a, b, c};
  Rotate {{1, 0, 0}, {cx, cy, cz}, data[5 * i + 4]} { Volume{v}; }
  Rotate {{0, 0, 1}, {cx, cy, cz}, data[5 * i + 3]} { Volume{v}; }
  blocks[] += v;
EndFor

Physical Volume("block:ice") = {blocks[]};
Physical Volume("block:sheet") = {sheet};
Physical Surface("boundary:top") = Surface In BoundingBox{-1e-6, -1e-6, ts - 1e-6, L + 1e-6, W + 1e-6, ts + 1e-6};
