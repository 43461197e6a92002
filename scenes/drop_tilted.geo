// A 1 m x 0.5 m ice block tilted by 20 degrees, its lowest corner 5 cm
// above a fixed floor [-1, 3] x [-0.25, 0]: dropped, it lands on the corner,
// tips onto its face and slides (scenes/energy_drop.toml). Physical groups:
// docs/meshing.md.
lc = DefineNumber[0.125, Name "Parameters/element size [m]"];

Point(1) = {-1, -0.25, 0, lc}; Point(2) = {3, -0.25, 0, lc};
Point(3) = {3, 0, 0, lc};      Point(4) = {-1, 0, 0, lc};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};

Point(5) = {0, 0.05, 0, lc}; Point(6) = {1, 0.05, 0, lc};
Point(7) = {1, 0.55, 0, lc}; Point(8) = {0, 0.55, 0, lc};
Line(5) = {5, 6}; Line(6) = {6, 7}; Line(7) = {7, 8}; Line(8) = {8, 5};
Curve Loop(2) = {5, 6, 7, 8}; Plane Surface(2) = {2};
Rotate {{0, 0, 1}, {0, 0.05, 0}, 20 * Pi / 180} { Surface{2}; }

Physical Surface("block:floor") = {1};
Physical Surface("block:ice") = {2};
