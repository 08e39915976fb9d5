// Renders views of a house plan offscreen (OSMesa, GL 3.3 core shaders): textured walls with
// door and window openings, floors, ceilings, bright windows, furniture; per-room lights plus
// ambient. Each view is drawn at `supersample` times the output size and box-filtered down,
// so small frames (60x60) are not aliased. One renderer per thread (it owns a GL context).
// ensures: the same pose gives the same bytes (llvmpipe is deterministic for a fixed build).
#pragma once

#include <memory>

#include "core/common/image.h"
#include "core/data/poses.h"
#include "render/scene/house_plan.h"

namespace lm {

class HouseRenderer {
  public:
    // supersample 0 = automatic (4 for frames up to 128 px, then 2, then 1).
    HouseRenderer(const HousePlan& plan, int size, int supersample = 0);
    ~HouseRenderer();
    HouseRenderer(const HouseRenderer&) = delete;
    HouseRenderer& operator=(const HouseRenderer&) = delete;

    int size() const;
    // An RGB size x size view from pose (x, y, z in metres; yaw/pitch as in core/data/poses.h).
    Image8 render(const Pose& pose);

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace lm
