# ifc_render: pictures of an IFC file's geometry as IfcPlusPlus reads it back (docs/ifc-*.png).
add_executable(ifc_render ifc_render.cpp)
target_link_libraries(ifc_render PRIVATE IfcPlusPlus::IfcPlusPlus IfcPlusPlus::carve PkgConfig::CAIRO Eigen3::Eigen)
