#pragma once
// A simulated CiA 402 servo drive on the CAN bus: the node a CANopen master configures and runs,
// for tests and simulation without hardware. It has
//   - an object dictionary (communication objects of CiA 301, drive objects of CiA 402, an
//     analogue input 0x6401 after CiA 401 for an absolute potentiometer, dummy mapping objects
//     0x0002..0x0007) behind an SDO server;
//   - NMT states with the boot-up message, a heartbeat producer (0x1017) and a consumer of the
//     master's heartbeat (0x1016): when it expires the drive sends EMCY 0x8130 and faults, so a
//     silent master leaves the drives without torque;
//   - PDOs exactly as mapped by the master, refusing a remap written in the wrong order the way
//     CANopenNode and Copley drives do: a mapping entry written while the PDO is valid or while
//     sub0 != 0, or sub0 written while the PDO is valid, is aborted with 0x06010000; an object
//     that cannot be mapped with 0x06040041; a mapping longer than 64 bits with 0x06040042;
//   - the CiA 402 power state machine (cia402.hpp) and cyclic synchronous torque mode
//     (0x6060 = 10): the target torque 0x6071 [per mille of the rated torque 0x6076] received in
//     a synchronous RPDO takes effect at the next SYNC and is applied only in operation enabled;
//     the torque actual value 0x6077 reports it;
//   - TPDOs sent at each n-th SYNC of their transmission type, with the feedback the owner set.
// The physics is the owner's: set_feedback() before a SYNC, applied_torque() after it.
// Faults for tests: fault() (EMCY and the fault state), stop_heartbeat(), drop_tpdos(),
// abort_write(), set_dead_motor().

#include <array>
#include <cstdint>
#include <string>

#include "armrehab/can/bus.hpp"
#include "armrehab/can/cia301.hpp"
#include "armrehab/can/cia402.hpp"
#include "armrehab/can/sdo_server.hpp"

namespace armrehab::can {

struct SimDriveParams {
  int node = 1;
  std::uint32_t rated_torque = 1000;  // 0x6076 [mN m] (motor side)
  std::uint32_t vendor_id = 0x00000A2B;  // 0x1018:1 (armrehab's simulation, not a real vendor)
  std::uint32_t product_code = 402;      // 0x1018:2
  std::uint32_t revision = 1;            // 0x1018:3
  std::uint32_t serial = 1;              // 0x1018:4
  std::string name = "armrehab sim drive";  // 0x1008
};

class SimDrive final : public SdoTarget {
 public:
  static constexpr int kPdos = 2;  // RPDO1-2, TPDO1-2

  SimDrive() = default;
  // Throws std::invalid_argument for a node outside 1..127.
  explicit SimDrive(const SimDriveParams& params);

  // Power on: the dictionary's defaults, NMT initialisation; the boot-up message leaves with the
  // next step().
  void power_on(double now);
  // One frame from the bus at time now [s]; responses go into out.
  void on_frame(double now, const Frame& frame, FrameBatch& out);
  // Timers (heartbeat producer and consumer) at time now [s].
  void step(double now, FrameBatch& out);

  // The physics: feedback sampled at the next SYNC [counts], [counts/s], analogue inputs
  // 0x6401:1..2 [raw].
  void set_feedback(std::int32_t position, std::int32_t velocity, std::int16_t analogue1 = 0,
                    std::int16_t analogue2 = 0);
  // The torque the drive applies [per mille of rated torque]; 0 unless operation enabled.
  std::int16_t applied_torque() const { return applied_; }
  double applied_torque_nm() const { return applied_ * 1e-6 * static_cast<double>(rated_torque_); }

  // Fault injection.
  void fault(double now, std::uint16_t emcy_code, FrameBatch& out);
  void stop_heartbeat() { heartbeat_stopped_ = true; }
  void drop_tpdos(bool drop) { drop_tpdos_ = drop; }
  // A dead motor (an open winding, a broken motor cable): no current flows, so the drive applies
  // no torque and its torque actual 0x6077, measured from the current, reads 0, while its state
  // machine still reports operation enabled. The drive sends no EMCY: it does not know.
  void set_dead_motor(bool dead) { dead_motor_ = dead; }
  // The next SDO write to index:sub is aborted with code.
  void abort_write(std::uint16_t index, std::uint8_t sub, std::uint32_t code);

  NmtState nmt() const { return nmt_; }
  cia402::PowerState power_state() const { return state_; }
  std::int8_t mode() const { return mode_; }
  int node() const { return node_; }
  std::uint16_t controlword() const { return controlword_; }
  std::uint16_t heartbeat_ms() const { return heartbeat_ms_; }
  std::uint32_t consumer() const { return consumer_; }
  std::int16_t quick_stop_option() const { return options_.quick_stop_option; }
  std::int16_t fault_reaction_option() const { return fault_reaction_; }
  std::uint16_t last_emcy() const { return last_emcy_; }
  std::uint32_t rated_torque() const { return rated_torque_; }
  int syncs() const { return syncs_; }

  std::uint32_t sdo_read(std::uint16_t index, std::uint8_t sub, std::uint8_t* out,
                         std::size_t capacity, std::size_t& size) override;
  std::uint32_t sdo_write(std::uint16_t index, std::uint8_t sub, const std::uint8_t* data,
                          std::size_t size) override;

 private:
  struct Pdo {
    std::uint32_t cob_id = kCobIdInvalid;
    std::uint8_t type = 1;  // transmission type
    PdoMapping map;
    int sync_count = 0;
    bool has_pending = false;  // RPDO received since the last SYNC
    Frame pending;
  };
  void reset_communication();
  void reset_application();
  void on_sync(double now, FrameBatch& out);
  void apply_rpdo(const Pdo& p, const Frame& f, FrameBatch& out);
  void apply_controlword(std::uint16_t cw, FrameBatch& out);
  bool object_size(std::uint16_t index, std::uint8_t sub, int& bits, bool& mappable) const;
  std::uint32_t object_value(std::uint16_t index, std::uint8_t sub) const;
  void send_emcy(std::uint16_t code, FrameBatch& out);

  SimDriveParams params_;
  int node_ = 1;
  SdoServer sdo_;
  NmtState nmt_ = NmtState::kBootUp;
  bool boot_pending_ = false;
  std::array<Pdo, kPdos> rpdo_{}, tpdo_{};
  std::uint16_t heartbeat_ms_ = 0;
  std::uint32_t consumer_ = 0;  // 0x1016:1 = (node << 16) | ms
  double next_heartbeat_ = 0;
  double last_master_heartbeat_ = -1;
  bool consumer_armed_ = false;
  cia402::PowerState state_ = cia402::PowerState::kNotReadyToSwitchOn;
  cia402::DriveOptions options_;
  std::int16_t fault_reaction_ = 0;
  std::uint16_t controlword_ = 0;
  std::int8_t mode_ = 0;
  std::int16_t target_torque_ = 0;
  std::uint16_t max_torque_ = 3000;  // 0x6072 [per mille]
  std::int16_t applied_ = 0;
  std::uint32_t rated_torque_ = 1000;
  bool fault_active_ = false;
  std::uint16_t last_emcy_ = 0;
  std::uint8_t error_register_ = 0;
  std::int32_t position_ = 0, velocity_ = 0;
  std::array<std::int16_t, 2> analogue_{};
  bool heartbeat_stopped_ = false;
  bool drop_tpdos_ = false;
  bool dead_motor_ = false;
  std::uint16_t abort_index_ = 0;
  std::uint8_t abort_sub_ = 0;
  std::uint32_t abort_code_ = 0;
  int syncs_ = 0;
};

}  // namespace armrehab::can
