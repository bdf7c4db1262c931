// The GAMES202 homework's prt.xml (conventions section 4, docs/formats.md): the parts of a nori
// scene a bake needs.
#pragma once

#include <string>

#include "prt_homework.h"

namespace prt::homework {

// The parts of a homework nori scene a bake needs. Paths are resolved relative to the xml.
struct HomeworkScene {
  std::string type = "unshadowed";  // unshadowed | shadowed | interreflection
  int bounce = 1;
  int sample_count = 100;  // PRTSampleCount
  std::string cubemap;     // folder, absolute or relative to the current directory
  std::string mesh;        // the one <mesh type="obj"> filename
  bool has_albedo = false; // <bsdf type="diffuse"><color name="albedo" value="r, g, b"/>
  float albedo[3] = {1, 1, 1};
};

// Reads prt.xml. Throws Failure (PRT_ERROR_IO / PRT_ERROR_BAD_INPUT) naming the file, and
// the element or attribute: a missing integrator of type prt, a type outside the three, a
// non-integer or negative count, no mesh, a mesh that is not obj, a malformed xml (with the
// parser's offset/line).
HomeworkScene read_homework_scene(const std::string& xml_path);

// HomeworkScene::type as prt's enum: "shadowed", "interreflection", else unshadowed.
prt_transport_type homework_transport_type(const std::string& type);

// The C form (prt_homework_scene_read): fills all of `out` (its size field included) from hs.
// PRT_ERROR_UNSUPPORTED naming xml_path when a path does not fit its field.
void homework_scene_to_c(const HomeworkScene& hs, const std::string& xml_path,
                         prt_homework_scene& out);

}  // namespace prt::homework
