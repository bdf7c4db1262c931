// The file formats prt reads and writes besides images and meshes, one module each: the
// homework's light.txt (conventions section 4) and prt's binary per-vertex transport file
// (docs/formats.md). The homework's prt.xml and transport.txt are lib/homework's.
#pragma once

#include "io/light_txt.hpp"
#include "io/prtt.hpp"
