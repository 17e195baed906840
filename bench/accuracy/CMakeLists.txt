# The accuracy protocols of `indoorfuse bench accuracy` on the public datasets in ../shared/data
# (docs/accuracy.md): one protocol per dataset, the registry in accuracy_run.cpp.
add_library(indoorfuse_accuracy STATIC accuracy_run.cpp steps_protocols.cpp ng_protocol.cpp imu_protocols.cpp
    ilc_protocol.cpp uji_protocol.cpp ipin_protocol.cpp kolakowski_protocol.cpp position_annotated_protocol.cpp)
target_include_directories(indoorfuse_accuracy PUBLIC ${PROJECT_SOURCE_DIR}/bench)
target_link_libraries(indoorfuse_accuracy PUBLIC indoorfuse_host)
indoorfuse_set_warnings(indoorfuse_accuracy)
