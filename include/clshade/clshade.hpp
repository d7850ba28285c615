// The core library (clshade::clshade), but for the OpenCL interop header. Files on disk and the
// demo geometry are clshade::io's: clshade/image_io.hpp and clshade/demo.hpp.
#pragma once

#include "clshade/context.hpp"
#include "clshade/errors.hpp"
#include "clshade/light_lists.hpp"
#include "clshade/reference.hpp"
#include "clshade/samples.hpp"
#include "clshade/scene.hpp"
#include "clshade/shader.hpp"
