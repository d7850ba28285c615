# Finds the dependencies of clshade::clshade; used by the build and by the installed package
# config. OpenImageIO is clshade::io's alone (clshadeIoDependencies.cmake).
include(CMakeFindDependencyMacro)
find_dependency(OpenCL)
find_dependency(nlohmann_json CONFIG)
find_dependency(glm CONFIG)
find_dependency(Threads)
