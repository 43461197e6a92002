// A 1 m x 0.5 m block resting on a fixed 2 m x 0.25 m floor, both meshed as
// structured grids of 0.125 m squares cut into two triangles each
// (alternating diagonals), so that every triangle on the contact has the
// same altitude h = 0.125 m to it: the penetration under the block's weight
// is then d = M g / (3 s L (1/h_floor + 1/h_block)) (scenes/penetration.toml,
// MECHANICS-NOTES section 2). Physical groups: docs/meshing.md.
// Keep the coincident points apart (gmsh merges them by default): a shared
// line would make the contact a bond facet.
Geometry.AutoCoherence = 0;

Point(1) = {-0.5, -0.25, 0}; Point(2) = {1.5, -0.25, 0};
Point(3) = {1.5, 0, 0};      Point(4) = {-0.5, 0, 0};
Point(5) = {0, 0, 0};        Point(6) = {1, 0, 0};
Point(7) = {1, 0.5, 0};      Point(8) = {0, 0.5, 0};

Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Line(5) = {5, 6}; Line(6) = {6, 7}; Line(7) = {7, 8}; Line(8) = {8, 5};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Curve Loop(2) = {5, 6, 7, 8}; Plane Surface(2) = {2};

// Node counts per line (cells + 1): floor 16 x 2, block 8 x 4.
Transfinite Curve{1, 3} = 17; Transfinite Curve{2, 4} = 3;
Transfinite Curve{5, 7} = 9;  Transfinite Curve{6, 8} = 5;
Transfinite Surface{1} Alternate; Transfinite Surface{2} Alternate;

Physical Surface("block:floor") = {1};
Physical Surface("block:ice") = {2};
Physical Curve("boundary:floor_top") = {3};
