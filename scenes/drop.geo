// Two ice blocks falling onto a fixed floor, the lower one 5 cm above it and
// the upper one offset so that it lands on the lower one's corner: contact
// with friction between free blocks and against a prescribed body within a
// fraction of a second (restart and stability tests, scenes/restart.toml).
// Floor [-1, 3] x [-0.25, 0]; block A [0, 1] x [0.05, 0.55]; block B
// [0.5, 1.5] x [0.65, 1.15] (metres). Physical groups: docs/meshing.md.
lc = DefineNumber[0.125, Name "Parameters/element size [m]"];

Point(1) = {-1, -0.25, 0, lc}; Point(2) = {3, -0.25, 0, lc};
Point(3) = {3, 0, 0, lc};      Point(4) = {-1, 0, 0, lc};
Point(5) = {0, 0.05, 0, lc};   Point(6) = {1, 0.05, 0, lc};
Point(7) = {1, 0.55, 0, lc};   Point(8) = {0, 0.55, 0, lc};
Point(9) = {0.5, 0.65, 0, lc}; Point(10) = {1.5, 0.65, 0, lc};
Point(11) = {1.5, 1.15, 0, lc}; Point(12) = {0.5, 1.15, 0, lc};

Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Line(5) = {5, 6}; Line(6) = {6, 7}; Line(7) = {7, 8}; Line(8) = {8, 5};
Line(9) = {9, 10}; Line(10) = {10, 11}; Line(11) = {11, 12}; Line(12) = {12, 9};

Curve Loop(1) = {1, 2, 3, 4};     Plane Surface(1) = {1};
Curve Loop(2) = {5, 6, 7, 8};     Plane Surface(2) = {2};
Curve Loop(3) = {9, 10, 11, 12};  Plane Surface(3) = {3};

Physical Surface("block:floor") = {1};
Physical Surface("block:ice") = {2, 3};
Physical Curve("boundary:floor_top") = {3};
