// Everything but the OpenCL interop header.
#pragma once

#include "clshade/context.hpp"
#include "clshade/errors.hpp"
#include "clshade/image_io.hpp"
#include "clshade/reference.hpp"
#include "clshade/samples.hpp"
#include "clshade/scene.hpp"
#include "clshade/shader.hpp"
