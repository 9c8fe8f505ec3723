#pragma once
// Pictures of hexcycle's objects: a surface with its chords drawn on it.
#include <string>

#include "core/chords.h"
#include "core/surface_mesh.h"
#include "io/render.h"

namespace hexcycle::io {

// One polyline per chord through edge midpoints and quad centres, lifted slightly off the
// surface; self-intersecting chords red and wider, the others in palette colours. O(n).
std::vector<Polyline> chord_polylines(const SurfaceMesh& mesh, const ChordSet& chords);

struct PictureOptions {
  RenderOptions render;
  bool chords = false;
  std::vector<Polyline> extra_lines;  // drawn on top of the chords (the cutting cycles of a solid with handles)
};

// The cutting cycles of a closed connected surface of genus > 0 (core/handles.h, by the §4.1
// edge costs as the pipeline finds them) as thick closed polylines; none for genus 0, or when
// they cannot be found (logged at debug). O(cutting_cycles).
std::vector<Polyline> cutting_cycle_polylines(const SurfaceMesh& mesh);

// Renders a surface (with its chords if asked) to a PNG file. Throws InputError on write
// failure, std::invalid_argument if chords are asked of a non-quad mesh. O(n + pixels).
void write_surface_picture(const std::string& path, const SurfaceMesh& mesh, const PictureOptions& options);

}  // namespace hexcycle::io
