#pragma once
// The 2D reference problems (the free elastic block and the pile of blocks
// above a floor, namespace rubble::reference), which the `rubble_reference2d`
// command and the benchmarks time: the tests build the same scenes from the
// same header rather than copies of them.
#include "apps/reference2d.h"
