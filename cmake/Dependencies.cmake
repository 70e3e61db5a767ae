# Every third-party library comes from a Debian 12 package (scripts/install-deps.sh installs them).
# Each is exposed as an imported target; modules link only what they use.

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(Threads REQUIRED)
find_package(pugixml REQUIRED)  # E57's XML section

if(NOT INDOORMAP_IO_ONLY)
  find_package(CLI11 REQUIRED)
  find_package(Boost 1.74 REQUIRED COMPONENTS graph)
  # OpenVDB ships a find module rather than a config file on Debian.
  list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
  find_package(OpenVDB REQUIRED)
  find_package(embree 3 REQUIRED)
  find_package(PNG REQUIRED)
  find_package(CGAL REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
  # IfcPlusPlus (Debian's libifcplusplus-dev: IFC4 classes, STEP reader and writer, carve geometry) installs
  # its libraries under /usr/lib/ifcplusplus without a CMake or pkg-config file.
  find_path(IFCPP_INCLUDE_DIR ifcpp/model/BuildingModel.h REQUIRED)
  find_library(IFCPP_LIBRARY IfcPlusPlus PATHS /usr/lib/ifcplusplus REQUIRED)
  find_library(IFCPP_CARVE_LIBRARY carve PATHS /usr/lib/ifcplusplus REQUIRED)
  add_library(IfcPlusPlus::IfcPlusPlus UNKNOWN IMPORTED)
  set_target_properties(IfcPlusPlus::IfcPlusPlus PROPERTIES IMPORTED_LOCATION ${IFCPP_LIBRARY}
                        INTERFACE_INCLUDE_DIRECTORIES ${IFCPP_INCLUDE_DIR})
  add_library(IfcPlusPlus::carve UNKNOWN IMPORTED)
  set_target_properties(IfcPlusPlus::carve PROPERTIES IMPORTED_LOCATION ${IFCPP_CARVE_LIBRARY}
                        INTERFACE_INCLUDE_DIRECTORIES ${IFCPP_INCLUDE_DIR})
  # report.html inlines three.js: the viewer in web/ is bundled by esbuild from the npm packages that
  # scripts/install-deps.sh installs there (npm ci, from web/package-lock.json).
  find_program(INDOORMAP_ESBUILD esbuild PATHS ${PROJECT_SOURCE_DIR}/web/node_modules/.bin NO_DEFAULT_PATH)
  if(NOT INDOORMAP_ESBUILD)
    message(FATAL_ERROR "web/node_modules is missing: run scripts/install-deps.sh (it runs 'npm ci' in web/)")
  endif()
endif()

# PCL: the PCD compression codec (lzf) in io, and the reference implementations our tests and
# benchmarks compare against. Only the components we use are searched, to keep configure fast.
# VTK (pulled in by PCL) names MPI::MPI_C in its targets without finding MPI itself (needs C enabled).
find_package(MPI QUIET COMPONENTS C)
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search filters surface QUIET)
add_library(indoormap_pcl INTERFACE)
target_include_directories(indoormap_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_link_libraries(indoormap_pcl INTERFACE ${PCL_LIBRARIES})
target_compile_definitions(indoormap_pcl INTERFACE ${PCL_DEFINITIONS})

if(INDOORMAP_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(INDOORMAP_BUILD_BENCH AND NOT INDOORMAP_IO_ONLY)
  find_package(benchmark REQUIRED)
endif()
