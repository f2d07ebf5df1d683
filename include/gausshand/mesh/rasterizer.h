// A small software z-buffer triangle rasterizer for synthetic depth, part-label and colour
// images. Triangles are given by camera-frame vertices (metres, OpenCV axes) and drawn
// with a pinhole camera; pixel (x, y) samples the image point (x, y) exactly (pixel centres
// at integer coordinates, as Camera::Project/Unproject use). Coverage uses fixed-point edge
// functions (1/256 pixel) with the top-left fill rule, so triangles sharing an edge never
// both cover, nor both miss, a pixel on it. Depth is the camera-frame z of the surface
// (perspective-correct: 1/z is interpolated linearly in the image), stored as float metres;
// a per-vertex scalar attribute (e.g. a shading intensity) is interpolated perspective-
// correctly too. Triangles crossing the near plane are clipped against it. Both faces are
// drawn (no back-face culling), so open meshes and planes render from either side.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"

namespace gausshand {

// The buffers one rasterization pass writes. `depth` 0 means "nothing drawn".
struct RasterTarget {
  DepthImage depth;               // metres (camera-frame z), 0 = empty
  LabelImage labels;              // per-triangle label of the front-most surface
  Image<float> attribute;         // interpolated vertex attribute (only when enabled)
  Image<int32_t> triangle;        // id of the front-most triangle, -1 = empty (if enabled)

  // Resizes the buffers to width x height and clears them (depth 0, labels 0, attribute 0,
  // triangle -1). The attribute and triangle buffers are allocated only when asked for.
  void Reset(int width, int height, bool with_attribute, bool with_triangle_ids);
};

struct RasterOptions {
  double near_m = 0.02;  // triangles are clipped at z = near_m (metres, > 0)
  bool IsValid(std::string* error) const;
};

// A triangle soup to draw: vertices in the camera frame (metres), index triples, one label
// per triangle, optionally one attribute value per vertex (empty = none).
struct RasterMesh {
  const std::vector<Eigen::Vector3f>* vertices_in_camera = nullptr;
  const std::vector<std::array<int, 3>>* triangles = nullptr;
  const std::vector<uint8_t>* triangle_labels = nullptr;
  const std::vector<float>* vertex_attribute = nullptr;  // optional
  int triangle_id_offset = 0;  // added to the triangle index in RasterTarget::triangle
};

// Draws `mesh` into `target` with a z-test against what is already there (nearer wins;
// equal depth keeps the earlier surface). Preconditions: options.IsValid(); target was
// Reset() to the camera's size; labels has one entry per triangle; the attribute (if
// given) one per vertex; all indices in range. Returns the number of pixels written (including overwritten ones).
int64_t RasterizeMesh(const Camera& camera, const RasterOptions& options, const RasterMesh& mesh,
                      RasterTarget* target);

// The front-most triangle at each pixel (index into `triangles`, -1 = none): RasterizeMesh
// of the triangles over `vertices_in_camera` (camera frame, metres) into a fresh target of
// the camera's size, without labels or attribute. For pictures that shade each pixel from
// the triangle drawn there. Preconditions as RasterizeMesh (indices in range).
Image<int32_t> RasterizeTriangleIds(const Camera& camera, const RasterOptions& options,
                                    const std::vector<Eigen::Vector3f>& vertices_in_camera,
                                    const std::vector<std::array<int, 3>>& triangles);

}  // namespace gausshand
