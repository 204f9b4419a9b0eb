// Points in the grid frame of a Terrain.
//
// The grid frame (used by every API): x runs along columns, y along rows, in
// metres from the grid's corner. Row 0 is the raster's first row (north for
// north-up rasters), and the centre of cell (row i, column j) is at
// x = (j + 0.5) * cell, y = (i + 0.5) * cell. z is the height above the
// bilinearly interpolated ground under (x, y) (AGL), in metres.
#pragma once

namespace uavrelay {

struct Point3 {
  double x = 0.0;  // metres along columns
  double y = 0.0;  // metres along rows
  double z = 0.0;  // metres above ground (AGL)
};

}  // namespace uavrelay
