# Finds OpenImageIO, which only clshade::io needs; used by the build (CLSHADE_IO) and by the
# installed package config (COMPONENTS io). The caller checks OpenImageIO_FOUND.
find_package(OpenImageIO CONFIG QUIET)

# Debian 12's OpenImageIO package names /usr/include/opencv4 as an include directory even when
# OpenCV is not installed, which CMake rejects. Keep only the directories that exist.
if(TARGET OpenImageIO::OpenImageIO)
  foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
    get_target_property(dirs OpenImageIO::OpenImageIO ${prop})
    if(dirs)
      set(kept)
      foreach(d ${dirs})
        if(EXISTS "${d}" OR d MATCHES "^\\$<")
          list(APPEND kept "${d}")
        endif()
      endforeach()
      set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${prop} "${kept}")
    endif()
  endforeach()
endif()
