// The Pinocchio model of a description (model.cpp).
#pragma once

#include <pinocchio/multibody.hpp>

#include "description.hpp"

namespace pp {

// The model (joints, placements, inertias, armature, gravity) and its tip frame's index.
pinocchio::Model build_model(const ModelDescription& description,
                             pinocchio::FrameIndex& tip_frame);

// Pinocchio's q of joint coordinates theta, one per degree of freedom (pp_pin.joint_coordinates):
// theta itself when nq = nv, else integrate(model, neutral(model), theta), which stores a
// continuous joint's angle as (cos, sin).
class Configuration {
 public:
  explicit Configuration(const pinocchio::Model& model);
  CRef operator()(const pinocchio::Model& model, CRef theta);

 private:
  bool identity_;
  Vec neutral_, theta_, q_;
};

}  // namespace pp
