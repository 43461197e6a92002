// A small 2D stack of ice blocks on a floor slab: three layers in running bond.
// Blocks are 0.8 m x 0.25 m; each layer is shifted by half a block so that
// every block rests on two below. Touching faces are shared lines, so the
// mesh is conforming across them and rubble records them as bond facets
// (freeze bonds may sit there; whether they do is the scene's choice).
// Units: metres. Physical groups follow rubble's naming (docs/meshing.md).
lc = DefineNumber[0.1, Name "Parameters/element size [m]"];
bw = 0.8; bh = 0.25;

// Layer 0 (bottom): two blocks, x in [0, 1.6].
Point(1) = {0, 0, 0, lc};    Point(2) = {bw, 0, 0, lc};    Point(3) = {2 * bw, 0, 0, lc};
Point(4) = {0, bh, 0, lc};   Point(5) = {bw, bh, 0, lc};   Point(6) = {2 * bw, bh, 0, lc};
// Layer 1: one block centred, x in [0.4, 1.2].
Point(7) = {bw / 2, bh, 0, lc};          Point(8) = {3 * bw / 2, bh, 0, lc};
Point(9) = {bw / 2, 2 * bh, 0, lc};      Point(10) = {3 * bw / 2, 2 * bh, 0, lc};
// Layer 2 (top): one block, x in [0.4, 1.2] shifted by a quarter block.
Point(11) = {3 * bw / 4, 2 * bh, 0, lc}; Point(12) = {7 * bw / 4, 2 * bh, 0, lc};
Point(13) = {3 * bw / 4, 3 * bh, 0, lc}; Point(14) = {7 * bw / 4, 3 * bh, 0, lc};

// Layer 0 top edge is split at the points of layer 1 so that faces are shared.
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 6};
Line(4) = {6, 8}; Line(5) = {8, 5}; Line(6) = {5, 7}; Line(7) = {7, 4}; Line(8) = {4, 1};
Line(9) = {2, 5};
// Layer 1.
Line(10) = {8, 10}; Line(11) = {10, 11}; Line(12) = {11, 9}; Line(13) = {9, 7};
// Layer 2.
Line(14) = {12, 14}; Line(15) = {14, 13}; Line(16) = {13, 11}; Line(17) = {10, 12};

Curve Loop(1) = {1, 9, 6, 7, 8};      Plane Surface(1) = {1};   // bottom left
Curve Loop(2) = {2, 3, 4, 5, -9};     Plane Surface(2) = {2};   // bottom right
Curve Loop(3) = {-6, -5, 10, 11, 12, 13}; Plane Surface(3) = {3}; // middle
Curve Loop(4) = {-11, 17, 14, 15, 16}; Plane Surface(4) = {4};  // top

// The floor: a slab [-0.2, 1.8] x [-0.1, 0] whose top shares the bottom
// faces of layer 0 (contact only: whether a bond sits there is the scene's
// choice; the default scene fixes the floor and bonds nothing).
Point(15) = {-0.2, 0, 0, lc}; Point(16) = {2 * bw + 0.2, 0, 0, lc};
Point(17) = {2 * bw + 0.2, -0.1, 0, lc}; Point(18) = {-0.2, -0.1, 0, lc};
Line(18) = {15, 1}; Line(19) = {3, 16}; Line(20) = {16, 17}; Line(21) = {17, 18}; Line(22) = {18, 15};
Curve Loop(5) = {22, 18, 1, 2, 19, 20, 21}; Plane Surface(5) = {5};

Physical Surface("block:ice") = {1, 2, 3, 4};
Physical Surface("block:floor") = {5};
Physical Curve("boundary:floor") = {1, 2};
Physical Curve("bond:freeze") = {5, 6, 9, 11};
