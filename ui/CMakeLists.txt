# The Qt5 console (architecture: the ui layer). Widgets live in cathnav_ui so that the QtTest
# widget tests link the same code as the `cathnav` executable; main.cpp is the only file of the
# executable itself. Headers are in include/cathnav/ui/ and are listed as sources so that AUTOMOC
# finds their Q_OBJECT classes; adding a file needs no edit here.
file(GLOB _ui_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER _ui_srcs EXCLUDE REGEX ".*/main\\.cpp$")
file(GLOB _ui_hdrs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/cathnav/ui/*.hpp)

add_library(cathnav_ui STATIC ${_ui_srcs} ${_ui_hdrs})
set_target_properties(cathnav_ui PROPERTIES AUTOMOC ON POSITION_INDEPENDENT_CODE ON)
target_include_directories(cathnav_ui PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(cathnav_ui PUBLIC cathnav_app cathnav_igtl cathnav_anatomy Qt5::Widgets Qt5::Charts PRIVATE cathnav_warnings)
cathnav_pch(cathnav_ui ${CATHNAV_PCH_CORE} <QtWidgets/QtWidgets> <QtCharts/QtCharts>)
# Where the shipped configuration lives when no --config is given (CATHNAV_CONFIG_DIR overrides).
target_compile_definitions(cathnav_ui PRIVATE CATHNAV_UI_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

add_executable(cathnav ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
set_target_properties(cathnav PROPERTIES AUTOMOC ON)
target_link_libraries(cathnav PRIVATE cathnav_ui cathnav_warnings)
