// The rules that decide what may go on the wire, and the kernel's frame layout, without a kernel.

#include "can_io/kernel_frame.hpp"

#include <gtest/gtest.h>

namespace hilemu::can_io {
namespace {

Frame frame(std::uint32_t id, std::uint8_t length, bool extended = false, bool fd = false) {
  Frame result;
  result.id = id;
  result.length = length;
  result.extended = extended;
  result.fd = fd;
  for (std::uint8_t index = 0; index < length; ++index) result.data[index] = static_cast<std::uint8_t>(0xA0 + index);
  return result;
}

TEST(KernelFrame, IdentifiersBeyondTheirFormatNeverReachTheBus) {
  canfd_frame kernel{};
  std::size_t size = 0;
  EXPECT_EQ(encode_kernel_frame(frame(0x7FF, 0), kernel, size), EncodeStatus::ok);
  EXPECT_EQ(encode_kernel_frame(frame(0x800, 0), kernel, size), EncodeStatus::identifier_out_of_range);
  EXPECT_EQ(encode_kernel_frame(frame(0x1FFFFFFF, 0, true), kernel, size), EncodeStatus::ok);
  EXPECT_EQ(encode_kernel_frame(frame(0x20000000, 0, true), kernel, size), EncodeStatus::identifier_out_of_range);
}

TEST(KernelFrame, LengthsFollowTheClassicAndFdDlcTables) {
  canfd_frame kernel{};
  std::size_t size = 0;
  EXPECT_EQ(encode_kernel_frame(frame(1, 8), kernel, size), EncodeStatus::ok);
  EXPECT_EQ(size, CAN_MTU);
  EXPECT_EQ(encode_kernel_frame(frame(1, 9), kernel, size), EncodeStatus::invalid_length);
  EXPECT_EQ(encode_kernel_frame(frame(1, 12, false, true), kernel, size), EncodeStatus::ok);
  EXPECT_EQ(size, CANFD_MTU);
  EXPECT_EQ(encode_kernel_frame(frame(1, 13, false, true), kernel, size), EncodeStatus::invalid_length);
  EXPECT_EQ(encode_kernel_frame(frame(1, 64, false, true), kernel, size), EncodeStatus::ok);
}

TEST(KernelFrame, FdOnlyFlagsAreRefusedOnClassicFramesAndRemoteOnFd) {
  canfd_frame kernel{};
  std::size_t size = 0;
  Frame switched = frame(1, 8);
  switched.bitrate_switch = true;
  EXPECT_EQ(encode_kernel_frame(switched, kernel, size), EncodeStatus::bitrate_switch_without_fd);
  Frame remote_fd = frame(1, 0, false, true);
  remote_fd.remote = true;
  EXPECT_EQ(encode_kernel_frame(remote_fd, kernel, size), EncodeStatus::remote_fd_frame);
}

TEST(KernelFrame, EncodeThenDecodeGivesTheSameFrame) {
  for (const Frame& original : {frame(0x123, 8), frame(0x18DAF110, 3, true), frame(0x456, 64, false, true),
                                frame(0x1ABCDEF0, 48, true, true), frame(0x7FF, 0)}) {
    canfd_frame kernel{};
    std::size_t size = 0;
    ASSERT_EQ(encode_kernel_frame(original, kernel, size), EncodeStatus::ok);
    const DecodedKernelFrame decoded = decode_kernel_frame(kernel, size);
    ASSERT_TRUE(decoded.valid);
    EXPECT_FALSE(decoded.error_frame);
    EXPECT_EQ(decoded.frame, original) << "id 0x" << std::hex << original.id;
  }
}

TEST(KernelFrame, FlagsMapToTheKernelBits) {
  Frame fd = frame(0x1ABCDEF0, 16, true, true);
  fd.bitrate_switch = true;
  canfd_frame kernel{};
  std::size_t size = 0;
  ASSERT_EQ(encode_kernel_frame(fd, kernel, size), EncodeStatus::ok);
  EXPECT_EQ(kernel.can_id, 0x1ABCDEF0U | CAN_EFF_FLAG);
  EXPECT_EQ(kernel.flags, CANFD_BRS);
  EXPECT_EQ(kernel.len, 16);

  Frame remote = frame(0x321, 0);
  remote.remote = true;
  remote.length = 4;  // a remote frame's DLC asks for 4 bytes but carries none
  ASSERT_EQ(encode_kernel_frame(remote, kernel, size), EncodeStatus::ok);
  EXPECT_EQ(kernel.can_id, 0x321U | CAN_RTR_FLAG);
  EXPECT_EQ(kernel.len, 4);
  const DecodedKernelFrame decoded = decode_kernel_frame(kernel, size);
  EXPECT_TRUE(decoded.frame.remote);
  EXPECT_EQ(decoded.frame.length, 4);
}

TEST(KernelFrame, ReceivedFdFlagsIncludingEsiAndFdfAreRead) {
  canfd_frame kernel{};
  kernel.can_id = 0x42;
  kernel.len = 2;
  kernel.flags = CANFD_BRS | CANFD_ESI | CANFD_FDF;  // FDF: newer kernels mark every FD frame
  const DecodedKernelFrame decoded = decode_kernel_frame(kernel, CANFD_MTU);
  EXPECT_TRUE(decoded.frame.fd);
  EXPECT_TRUE(decoded.frame.bitrate_switch);
  EXPECT_TRUE(decoded.error_state_indicator);
}

TEST(KernelFrame, ErrorFramesAndUnknownSizesAreRecognised) {
  canfd_frame kernel{};
  kernel.can_id = CAN_ERR_FLAG | 0x40;
  kernel.len = 8;
  const DecodedKernelFrame error = decode_kernel_frame(kernel, CAN_MTU);
  EXPECT_TRUE(error.valid);
  EXPECT_TRUE(error.error_frame);
  EXPECT_EQ(error.frame.id, 0x40U);
  EXPECT_FALSE(decode_kernel_frame(kernel, 10).valid);  // e.g. a CAN XL frame or a short read
}

TEST(KernelFrame, AnOverlongLengthFromTheKernelIsClampedNotTrusted) {
  canfd_frame kernel{};
  kernel.can_id = 0x10;
  kernel.len = 15;  // impossible for a classic frame
  EXPECT_EQ(decode_kernel_frame(kernel, CAN_MTU).frame.length, 8);
}

TEST(KernelFrame, EveryStatusHasAText) {
  EXPECT_STREQ(to_string(EncodeStatus::identifier_out_of_range), "identifier out of range");
  EXPECT_STREQ(to_string(EncodeStatus::invalid_length), "invalid payload length");
}

}  // namespace
}  // namespace hilemu::can_io
