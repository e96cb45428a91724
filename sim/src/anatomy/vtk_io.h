// VTK PolyData read from the two file forms the field's tools write (private to sim): the XML
// `.vtp` (VMTK, Slicer, ParaView) and the legacy `.vtk` (POLYDATA, or an UNSTRUCTURED_GRID whose
// line / polygon cells are taken). Only what an anatomy needs is kept: points, line and polygon
// cells, and the point-data arrays (radii). Coordinates stay in the file's unit; the callers scale.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/status.h"
#include "sim/types.h"

namespace sim::vtk {

/// One point-data array: `components` values per point, as doubles.
struct Array {
  std::string name;
  int components = 1;
  std::vector<double> values;
  std::string where;  ///< file and line of the array, for messages
};

struct PolyData {
  std::vector<Vec3> points;                ///< file unit; finite (checked on reading)
  std::vector<std::vector<int64_t>> lines;  ///< polylines as point indices (in range)
  std::vector<std::vector<int64_t>> polys;  ///< polygons (triangle strips already split)
  std::vector<Array> point_data;
  int other_cells = 0;                      ///< vertices, volume cells: not used
  std::string where_points;                 ///< file and line of the points, for messages
};

/// A `.vtp` file: ascii, binary (base64) or appended (raw or base64) arrays, uncompressed or
/// zlib-compressed, header UInt32 or UInt64, either byte order; several pieces are concatenated.
Result<PolyData> ReadVtp(const std::string& path);
/// A legacy `.vtk` file (ASCII or BINARY; versions 2 to 5.1): POLYDATA or UNSTRUCTURED_GRID.
Result<PolyData> ReadLegacyVtk(const std::string& path);

/// Base64 text to bytes. Padding may end any 4-character group (VTK encodes a compressed array's
/// header and its blocks separately, back to back); whitespace is skipped. False at the first
/// character that is not base64, with its offset in `bad`.
bool DecodeBase64(const std::string& text, std::string& out, size_t* bad);

}  // namespace sim::vtk
