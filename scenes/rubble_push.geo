// A field of loose ice blocks on a fixed floor, pushed sideways by a wall
// (scenes/rubble_push.toml): three rows of 1 m x 0.4 m blocks in running
// bond, 0.3 m apart within a row, 24, 23 and 22 blocks a row (about 32 m). The wall
// closes the gaps one after another: a compaction front runs into the
// field, ahead of which the blocks are at rest (the sleeping study,
// validation/sleeping). Physical groups: docs/meshing.md. Coincident
// points stay apart (AutoCoherence = 0): touching blocks contact, they
// are not bonded.
Geometry.AutoCoherence = 0;
lc = DefineNumber[0.25, Name "Parameters/element size [m]"];
n = DefineNumber[24, Name "Parameters/blocks per row"];

// Floor [-1, 45] x [-0.3, 0].
Point(1) = {-1, -0.3, 0, 1}; Point(2) = {45, -0.3, 0, 1};
Point(3) = {45, 0, 0, 1};    Point(4) = {-1, 0, 0, 1};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};

// The wall [1.6, 1.9] x [0.001, 1.5], 0.3 m left of the first block.
Point(5) = {1.6, 0.001, 0, lc}; Point(6) = {1.9, 0.001, 0, lc};
Point(7) = {1.9, 1.5, 0, lc};   Point(8) = {1.6, 1.5, 0, lc};
Line(5) = {5, 6}; Line(6) = {6, 7}; Line(7) = {7, 8}; Line(8) = {8, 5};
Curve Loop(2) = {5, 6, 7, 8}; Plane Surface(2) = {2};

// Rows 0 and 2 at x0 = 2.2 + 1.3 i, row 1 offset by half a pitch; each row
// two blocks shorter at the ends than the one below, so that every block of
// rows 1 and 2 bridges two blocks below it (an end block resting on one
// would tip over).
k = 0;
For r In {0 : 2}
  For i In {(r > 0 ? 1 : 0) : n - 1 - (r > 1 ? 1 : 0)}
    x0 = 2.2 + 1.3 * i - 0.65 * (r % 2);
    y0 = 0.4 * r;
    p = newp;
    Point(p) = {x0, y0, 0, lc};           Point(p + 1) = {x0 + 1, y0, 0, lc};
    Point(p + 2) = {x0 + 1, y0 + 0.4, 0, lc}; Point(p + 3) = {x0, y0 + 0.4, 0, lc};
    l = newl;
    Line(l) = {p, p + 1}; Line(l + 1) = {p + 1, p + 2};
    Line(l + 2) = {p + 2, p + 3}; Line(l + 3) = {p + 3, p};
    c = newll;
    Curve Loop(c) = {l, l + 1, l + 2, l + 3};
    s = news;
    Plane Surface(s) = {c};
    blocks[k] = s;
    k += 1;
  EndFor
EndFor

Physical Surface("block:floor") = {1};
Physical Surface("block:wall") = {2};
Physical Surface("block:ice") = {blocks[]};
