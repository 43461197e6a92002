// The 2D punch-through domain of thesis Fig. 4.9 (Publication IV): rubble
// of thickness h and width w under a consolidated layer of thickness tc whose
// upper boundary is rigid, except over the indentor section of width wi in
// the middle, which is cut from the rest of the layer and pushed down.
// The rubble is a simple regular arrangement (not random): rows of bl x bt
// blocks in running bond, every other row shifted by half a block, so that
// every block touches its neighbours along shared faces. Units: metres.
//
// Coordinates: x across the domain, y up; y = 0 is the underside of the
// consolidated layer, the rubble fills -h <= y <= 0. w must be a multiple of
// bl, h a multiple of bt.
//
// Physical groups (docs/meshing.md):
//   block:ice            the rubble blocks (one body each)
//   block:consolidated   the three sections of the consolidated layer
//   bond:freeze          faces shared by two blocks, or a block and the layer
//   bond:cut             the two cuts between the indentor section and the layer
//                        (shared faces, so rubble pairs their nodes; a scene
//                        gives this interface no bond strength)
//   boundary:top         top of the layer outside the indentor (rigid)
//   boundary:indentor    top of the indentor section (prescribed motion)
//   boundary:left, boundary:right, boundary:bottom   domain sides
SetFactory("OpenCASCADE");
lc = DefineNumber[0.25, Name "Parameters/element size [m]"];
w = DefineNumber[10.0, Name "Parameters/domain width w [m]"];
h = DefineNumber[3.0, Name "Parameters/rubble thickness h [m]"];
tc = DefineNumber[0.6, Name "Parameters/consolidated layer thickness [m]"];
wi = DefineNumber[2.0, Name "Parameters/indentor width [m]"];
bl = DefineNumber[1.0, Name "Parameters/block length [m]"];
bt = DefineNumber[0.5, Name "Parameters/block thickness [m]"];
eps = 1e-6 * w;

Mesh.MeshSizeMax = lc;
Geometry.ToleranceBoolean = eps;
xl = (w - wi) / 2;
xr = (w + wi) / 2;

// Consolidated layer: left part, indentor section, right part.
layer[] = {};
s = news; Rectangle(s) = {0, 0, 0, xl, tc}; layer[] += s;
s = news; Rectangle(s) = {xl, 0, 0, wi, tc}; layer[] += s;
s = news; Rectangle(s) = {xr, 0, 0, w - xr, tc}; layer[] += s;

// Rubble: nrow rows of blocks in running bond, from the layer down.
nb = Floor(w / bl + 0.5);
nrow = Floor(h / bt + 0.5);
blocks[] = {};
For r In {0 : nrow - 1}
  y0 = -(r + 1) * bt;
  If (r % 2 == 0)
    For k In {0 : nb - 1}
      s = news; Rectangle(s) = {k * bl, y0, 0, bl, bt}; blocks[] += s;
    EndFor
  Else
    s = news; Rectangle(s) = {0, y0, 0, bl / 2, bt}; blocks[] += s;
    For k In {1 : nb - 1}
      s = news; Rectangle(s) = {(k - 0.5) * bl, y0, 0, bl, bt}; blocks[] += s;
    EndFor
    s = news; Rectangle(s) = {w - bl / 2, y0, 0, bl / 2, bt}; blocks[] += s;
  EndIf
EndFor

// Conforming: touching faces become shared curves. No surface is split (the
// blocks do not overlap), so the surface tags survive.
BooleanFragments{ Surface{layer[], blocks[]}; Delete; }{}

// Shared curves: every boundary curve of a surface that is not on the outer
// boundary of the whole domain.
shared[] = Unique(Abs(Boundary{ Surface{layer[], blocks[]}; }));
shared[] -= Abs(CombinedBoundary{ Surface{layer[], blocks[]}; });
cut[] = Curve In BoundingBox{xl - eps, -eps, -eps, xl + eps, tc + eps, eps};
cut[] += Curve In BoundingBox{xr - eps, -eps, -eps, xr + eps, tc + eps, eps};
shared[] -= cut[];

Physical Surface("block:ice") = {blocks[]};
Physical Surface("block:consolidated") = {layer[]};
Physical Curve("bond:freeze") = {shared[]};
Physical Curve("bond:cut") = {cut[]};
top[] = Curve In BoundingBox{-eps, tc - eps, -eps, xl + eps, tc + eps, eps};
top[] += Curve In BoundingBox{xr - eps, tc - eps, -eps, w + eps, tc + eps, eps};
Physical Curve("boundary:top") = {top[]};
Physical Curve("boundary:indentor") = Curve In BoundingBox{xl - eps, tc - eps, -eps, xr + eps, tc + eps, eps};
Physical Curve("boundary:left") = Curve In BoundingBox{-eps, -h - eps, -eps, eps, tc + eps, eps};
Physical Curve("boundary:right") = Curve In BoundingBox{w - eps, -h - eps, -eps, w + eps, tc + eps, eps};
Physical Curve("boundary:bottom") = Curve In BoundingBox{-eps, -h - eps, -eps, w + eps, -h + eps, eps};
