// Names of the shading options' enums, for the tools and for messages.
#include "clshade/errors.hpp"
#include "clshade/shader.hpp"

namespace clshade {

const char* to_string(Precision precision) {
  switch (precision) {
    case Precision::Reference:
      return "reference";
    case Precision::Precise:
      return "precise";
    case Precision::Fast:
      return "fast";
  }
  return "?";
}

const char* to_string(KernelShape shape) {
  switch (shape) {
    case KernelShape::Auto:
      return "auto";
    case KernelShape::Vector:
      return "vector";
    case KernelShape::Scalar:
      return "scalar";
  }
  return "?";
}

const char* to_string(Specialise specialise) {
  switch (specialise) {
    case Specialise::Never:
      return "never";
    case Specialise::WhenReady:
      return "when-ready";
    case Specialise::Always:
      return "always";
  }
  return "?";
}

Precision parse_precision(const std::string& name) {
  for (Precision p : {Precision::Reference, Precision::Precise, Precision::Fast})
    if (name == to_string(p)) return p;
  throw InputError("unknown precision '" + name + "' (use reference, precise or fast)");
}

KernelShape parse_kernel_shape(const std::string& name) {
  for (KernelShape s : {KernelShape::Auto, KernelShape::Vector, KernelShape::Scalar})
    if (name == to_string(s)) return s;
  throw InputError("unknown kernel shape '" + name + "' (use auto, vector or scalar)");
}

Specialise parse_specialise(const std::string& name) {
  for (Specialise s : {Specialise::Never, Specialise::WhenReady, Specialise::Always})
    if (name == to_string(s)) return s;
  throw InputError("unknown specialisation policy '" + name +
                   "' (use never, when-ready or always)");
}

}  // namespace clshade
