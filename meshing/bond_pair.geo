// Two ice blocks sharing one face: the single freeze-bond test.
// Block A: [0, 1] x [0, 0.5]; block B: [0, 1] x [0.5, 1] (metres).
// The shared line 0.5 m above the base is the bond interface.
// Physical groups follow rubble's naming (docs/meshing.md):
//   block:<material>  surfaces, one body per surface
//   boundary:<name>   lines for loads and supports
//   bond:<name>       lines shared by two blocks where freeze bonds sit
lc = DefineNumber[0.1, Name "Parameters/element size [m]"];
w = 1.0; h = 0.5;

Point(1) = {0, 0, 0, lc};
Point(2) = {w, 0, 0, lc};
Point(3) = {w, h, 0, lc};
Point(4) = {0, h, 0, lc};
Point(5) = {w, 2 * h, 0, lc};
Point(6) = {0, 2 * h, 0, lc};

Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4}; // the shared face
Line(4) = {4, 1};
Line(5) = {3, 5};
Line(6) = {5, 6};
Line(7) = {6, 4};

Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Curve Loop(2) = {-3, 5, 6, 7};
Plane Surface(2) = {2};

Physical Surface("block:ice") = {1, 2};
Physical Curve("boundary:bottom") = {1};
Physical Curve("boundary:top") = {6};
Physical Curve("bond:freeze") = {3};
