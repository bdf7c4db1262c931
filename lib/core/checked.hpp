// Forwarding header: checked arithmetic lives in lib/common/checked.hpp. Kept only for
// lib/bake/bake.cpp and lib/env/project.cpp (another branch's files); remove once they include
// common/checked.hpp.
#pragma once
#include "common/checked.hpp"
