# The experiments and the report (include/pa10/experiments/, not installed): the embedded default
# arm (the runtime over the controller and tracker emulators on simulated time), the paper's
# experiment and the point-selection experiments on the twin, the fault soak, the report page.
# These link the emulators and the twin; the runtime never does.
add_library(pa10_experiments STATIC experiment.cpp report.cpp embedded.cpp soak.cpp robustness.cpp demo.cpp plot.cpp)
add_library(pa10::experiments ALIAS pa10_experiments)
target_include_directories(pa10_experiments PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(pa10_experiments PUBLIC pa10::runtime pa10::calib pa10::io pa10::vcan pa10::drivers PRIVATE pa10::options)
