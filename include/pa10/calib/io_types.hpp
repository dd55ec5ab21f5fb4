#pragma once
/// @file io_types.hpp
/// The offline library speaks the io layer's vocabulary (pa10::io): measurements and CSV tables,
/// robot descriptions, calibrations. They are declared in namespace pa10::calib too, so that the
/// calibration code names them as its own.
#include "pa10/io/calibration_file.hpp"
#include "pa10/io/csv.hpp"
#include "pa10/io/robot_io.hpp"

namespace pa10::calib {
using io::Calibration;
using io::CrossValidation;
using io::CsvTable;
using io::CsvWriter;
using io::CvRow;
using io::FitReport;
using io::FitSummary;
using io::Measurement;
using io::NetworkSummary;
using io::ResidualSummary;
using io::UnmodelledFieldSummary;
using io::export_header;
using io::find_method;
using io::joint_columns;
using io::joints_from;
using io::load_calibration;
using io::load_robot_yaml;
using io::make_compensator_params;
using io::measurements_from;
using io::parse_csv;
using io::parse_robot_yaml;
using io::position_columns;
using io::positions_from;
using io::read_csv;
using io::read_text_file;
using io::robot_to_yaml;
using io::save_calibration;
using io::shipped_data_dir;
using io::write_joints;
using io::write_measurements;
using io::write_positions;
using io::write_rows;
}  // namespace pa10::calib
