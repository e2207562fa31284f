// The two dicts the Python package hands the core, read into the renderer's types: the core scene
// (docs/core-scene.md) into SceneData, the options (rtsss.options.check_options) into RenderSettings. Each
// bad field is one std::invalid_argument naming it (nanobind turns it into a ValueError).
#pragma once

#include <nanobind/nanobind.h>

#include <memory>
#include <string>

#include "../render/option_table.h"
#include "../render/scene_data.h"
#include "../render/scene_input.h"

namespace rtsss::py {

[[noreturn]] void fail(const std::string& path, const std::string& what);
render::RenderSettings settings(const nanobind::dict& options);
render::CameraInput camera_input(nanobind::handle camera);
std::unique_ptr<render::SceneData> parse_scene(nanobind::dict core, const render::RenderSettings& rs);

}  // namespace rtsss::py
