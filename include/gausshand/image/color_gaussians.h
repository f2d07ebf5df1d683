// Colour views as sums of 2D Gaussians (docs/multiview.md; Sridhar et al. ICCV 2013, 3DV
// 2014): a quadtree over the hand's region of a calibrated colour view whose leaves are
// cells of near-uniform colour, each one an isotropic 2D Gaussian carrying its mean colour.
// This is what the colour term of the energy (energy/color_energy.h) compares the projected
// model Gaussians with, as ImageGaussians (image/quadtree.h) are for depth.
//
// Colours are RGB in [0, 1], the colour space of the model Gaussians' `color`
// (model/hand_model.h). Pixel coordinates are the colour view's own (its Camera).
#pragma once

#include <vector>

#include <Eigen/Core>

namespace gausshand {

// One colour image Gaussian: a quadtree leaf.
struct ColorImageGaussian {
  Eigen::Vector2d mean_px = Eigen::Vector2d::Zero();  // pixel coordinates in the view
  double sigma_px = 1.0;                               // isotropic standard deviation, pixels
  Eigen::Vector3d color = Eigen::Vector3d::Zero();     // mean RGB of the leaf's pixels, [0, 1]
  double skin = 0.0;      // mean skin probability of the leaf's pixels, [0, 1]
  int x = 0, y = 0, size_px = 1;  // the leaf cell (top-left, side)
  int pixel_count = 0;            // pixels of the hand's region in the cell
};

// The decomposition of one colour view.
struct ColorImageGaussians {
  int width = 0, height = 0;  // the view's image size
  std::vector<ColorImageGaussian> gaussians;
  // Sum over Gaussians of D_jj = pi sigma_j^2 (normaliser of the colour similarity).
  double self_overlap = 0.0;
};

}  // namespace gausshand
