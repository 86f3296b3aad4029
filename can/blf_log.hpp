#pragma once
// The Vector BLF frame-log format (binary logging format of CANoe, CANalyzer, CANape, Vector's
// loggers), read and written so that traces from the ECU team's tools decode and replay here and a
// hilemu recording opens in theirs. The object layouts this implements, what is skipped and
// counted: docs/logs.md ("Vector BLF").
//
// Reading streams: the file header, then objects one at a time, LOG_CONTAINER objects inflated
// (zlib) one at a time. Memory is bounded by the limits below whatever the file's size: one
// compressed container (max_container_bytes) and its inflated bytes plus the part of an object
// carried over from the container before (at most 2 x max_container_bytes): under 48 MiB for a
// hostile file, under 1 MiB for what Vector's tools and hilemu write (128 KiB containers).
// Frames: CAN_MESSAGE, CAN_MESSAGE2, CAN_FD_MESSAGE, CAN_FD_MESSAGE_64 (classic frames in them too),
// CAN_ERROR and CAN_ERROR_EXT (error frames); times: the header's start date (taken as UTC) plus
// each object's offset, in nanoseconds (objects in 10 us units too). Other object types are records
// of kind other (counted). Errors are located by byte offset (the container's, for an object inside
// one): a wrong signature, a truncated object, an object size past the end or smaller than its
// header throw even when lenient (the file cannot be read further); a bad zlib stream, an unknown
// compression, a bad DLC, a time earlier than the frame before (unless hilemu declared that times may
// go back, below) are skipped and counted when lenient.
//
// Writing: a 144-byte header (start date: the earliest time of the first container, to the
// millisecond, written with it; sizes, count and stop date patched at close when the output can
// seek), CAN_MESSAGE for classic frames, CAN_FD_MESSAGE_64 for CAN FD, CAN_ERROR_EXT for error
// frames (the SocketCAN error classes in its id field, the 8 data bytes as they are), nanosecond
// times, objects in zlib LOG_CONTAINERs of 128 KiB.
// What BLF cannot carry goes in APP_TEXT objects other readers pass over, so that candump -> BLF ->
// candump is byte-identical: `hilemu: channel N is NAME`, `hilemu: direction unknown|known`.
// Entries are written in the order given: a recording's input.log of several buses goes back in time
// (each bus drained in turn) and its replay needs that order. The first time that goes back is marked
// with an APP_TEXT `hilemu: times may go back`, after which hilemu's reader accepts it. A time before
// the start of a container already written cannot be an object's (unsigned) offset: refused.

#include <cstddef>

#include "can/frame_log.hpp"
#include "can/frame_log_formats.hpp"

namespace hilemu::can {

constexpr std::size_t blf_max_container_bytes = 16U << 20;  // compressed or inflated, per container

// Its registration (frame_log_formats.cpp lists it).
const FrameLogFormat& blf_frame_log_format();

}  // namespace hilemu::can
