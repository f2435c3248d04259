# MuJoCo 2.2 (Debian's libmujoco-dev) and OSMesa.
find_package(mujoco 2.2 REQUIRED CONFIG)
# Debian's exported include dirs name /usr/include/libqhull_r, present only with libqhull-dev:
# drop directories that do not exist rather than fail at generate time.
get_target_property(_mj_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
if(_mj_inc)
  set(_mj_keep)
  foreach(_dir IN LISTS _mj_inc)
    if(EXISTS "${_dir}" OR _dir MATCHES "^\\$<")
      list(APPEND _mj_keep "${_dir}")
    endif()
  endforeach()
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mj_keep}")
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
