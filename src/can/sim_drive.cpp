#include "armrehab/can/sim_drive.hpp"

#include <algorithm>
#include <stdexcept>

#include "armrehab/can/sdo.hpp"

namespace armrehab::can {

namespace {

using cia402::PowerState;

bool is_dummy(std::uint16_t index) { return index >= 0x0002 && index <= 0x0007; }
int dummy_bits(std::uint16_t index) {
  switch (index) {
    case 0x0002: case 0x0005: return 8;
    case 0x0003: case 0x0006: return 16;
    default: return 32;
  }
}

}  // namespace

SimDrive::SimDrive(const SimDriveParams& params) : params_(params), node_(params.node) {
  if (!valid_node(params.node)) {
    throw std::invalid_argument("sim drive: node id " + std::to_string(params.node) + " is outside [1, 127]");
  }
  sdo_ = SdoServer(node_);
}

void SimDrive::reset_communication() {
  for (int k = 0; k < kPdos; ++k) {
    rpdo_[k] = Pdo{};
    tpdo_[k] = Pdo{};
    // Predefined connection set, all invalid until the master configures them.
    rpdo_[k].cob_id = kCobIdInvalid | rpdo_id(k + 1, node_);
    tpdo_[k].cob_id = kCobIdInvalid | tpdo_id(k + 1, node_);
    rpdo_[k].type = 0xFF;
    tpdo_[k].type = 0xFF;
  }
  heartbeat_ms_ = 0;
  consumer_ = 0;
  consumer_armed_ = false;
  last_master_heartbeat_ = -1;
}

void SimDrive::reset_application() {
  state_ = PowerState::kNotReadyToSwitchOn;
  options_ = cia402::DriveOptions{};
  fault_reaction_ = 0;
  controlword_ = 0;
  mode_ = 0;
  target_torque_ = 0;
  applied_ = 0;
  max_torque_ = 3000;
  rated_torque_ = params_.rated_torque;
  fault_active_ = false;
  error_register_ = 0;
}

void SimDrive::power_on(double now) {
  reset_application();
  reset_communication();
  nmt_ = NmtState::kBootUp;
  boot_pending_ = true;
  next_heartbeat_ = now;
  syncs_ = 0;
  heartbeat_stopped_ = false;
  drop_tpdos_ = false;
}

void SimDrive::set_feedback(std::int32_t position, std::int32_t velocity, std::int16_t analogue1,
                            std::int16_t analogue2) {
  position_ = position;
  velocity_ = velocity;
  analogue_ = {analogue1, analogue2};
}

void SimDrive::abort_write(std::uint16_t index, std::uint8_t sub, std::uint32_t code) {
  abort_index_ = index;
  abort_sub_ = sub;
  abort_code_ = code;
}

void SimDrive::send_emcy(std::uint16_t code, FrameBatch& out) {
  last_emcy_ = code;
  Emcy e;
  e.node = static_cast<std::uint8_t>(node_);
  e.error_code = code;
  e.error_register = error_register_;
  out.push(encode_emcy(e));
}

void SimDrive::fault(double, std::uint16_t emcy_code, FrameBatch& out) {
  // Fault reaction option 0: the power stage off at once, the motor free (fault reaction active,
  // then fault at the next step).
  fault_active_ = true;
  error_register_ |= 0x01;  // generic error
  if ((emcy_code >> 8) >= 0x80 && (emcy_code >> 8) <= 0x87) error_register_ |= 0x10;  // communication
  applied_ = 0;
  if (state_ != PowerState::kFault) state_ = PowerState::kFaultReactionActive;
  send_emcy(emcy_code, out);
}

void SimDrive::apply_controlword(std::uint16_t cw, FrameBatch& out) {
  const std::uint16_t prev = controlword_;
  controlword_ = cw;
  if (state_ == PowerState::kFault && cia402::fault_reset_edge(prev, cw)) {
    // The injected causes are transient: a reset clears them; EMCY 0x0000 says so.
    fault_active_ = false;
    error_register_ = 0;
    send_emcy(0x0000, out);
  }
  state_ = cia402::drive_transition(state_, prev, cw, fault_active_, true, options_);
  if (state_ != PowerState::kOperationEnabled) applied_ = 0;
}

void SimDrive::apply_rpdo(const Pdo& p, const Frame& f, FrameBatch& out) {
  std::uint32_t v[kMaxPdoEntries];
  if (!unpack_pdo(f, p.map, v)) {
    send_emcy(0x8210, out);  // PDO not processed due to length error
    return;
  }
  for (int i = 0; i < p.map.count; ++i) {
    const PdoEntry& e = p.map.entries[i];
    if (e.index == 0x6071) target_torque_ = static_cast<std::int16_t>(v[i]);
    if (e.index == 0x6060) mode_ = static_cast<std::int8_t>(v[i]);
    if (e.index == 0x6040) apply_controlword(static_cast<std::uint16_t>(v[i]), out);
  }
}

void SimDrive::on_sync(double, FrameBatch& out) {
  ++syncs_;
  // Synchronous RPDOs received since the last SYNC take effect now.
  for (auto& p : rpdo_) {
    if (p.has_pending && p.type <= 240) apply_rpdo(p, p.pending, out);
    p.has_pending = false;
  }
  // CST: the target torque, limited by 0x6072, in operation enabled only.
  if (state_ == PowerState::kOperationEnabled && mode_ == cia402::kModeCyclicSynchronousTorque && !dead_motor_) {
    const int lim = max_torque_;
    applied_ = static_cast<std::int16_t>(std::clamp<int>(target_torque_, -lim, lim));
  } else {
    applied_ = 0;
  }
  for (auto& p : tpdo_) {
    if ((p.cob_id & kCobIdInvalid) || p.type > 240) continue;
    const int every = p.type == 0 ? 1 : p.type;
    if (++p.sync_count < every) continue;
    p.sync_count = 0;
    if (drop_tpdos_) continue;
    std::uint32_t v[kMaxPdoEntries];
    for (int i = 0; i < p.map.count; ++i) v[i] = object_value(p.map.entries[i].index, p.map.entries[i].sub);
    out.push(pack_pdo(p.cob_id & kMaxStandardId, p.map, v));
  }
}

void SimDrive::on_frame(double now, const Frame& f, FrameBatch& out) {
  if (f.id == kNmtId) {
    const auto m = decode_nmt(f);
    if (!m || (m->node != 0 && m->node != node_)) return;
    switch (m->command) {
      case NmtCommand::kStart: if (nmt_ != NmtState::kBootUp) nmt_ = NmtState::kOperational; break;
      case NmtCommand::kStop: nmt_ = NmtState::kStopped; break;
      case NmtCommand::kPreOperational: nmt_ = NmtState::kPreOperational; break;
      case NmtCommand::kResetNode:
        reset_application();
        reset_communication();
        nmt_ = NmtState::kBootUp;
        boot_pending_ = true;
        break;
      case NmtCommand::kResetCommunication:
        reset_communication();
        nmt_ = NmtState::kBootUp;
        boot_pending_ = true;
        break;
    }
    if (nmt_ != NmtState::kOperational) applied_ = 0;
    return;
  }
  if (nmt_ == NmtState::kBootUp) return;
  // The master's heartbeat, for the consumer.
  if (const auto hb = decode_heartbeat(f)) {
    if (consumer_ && hb->node == ((consumer_ >> 16) & 0x7F)) {
      last_master_heartbeat_ = now;
      consumer_armed_ = (consumer_ & 0xFFFF) != 0;
    }
    return;
  }
  if (nmt_ == NmtState::kStopped) return;
  if (f.id == kSdoRxBase + static_cast<std::uint32_t>(node_)) {
    if (const auto r = sdo_.handle(f, *this)) out.push(*r);
    return;
  }
  if (nmt_ != NmtState::kOperational) return;
  if (decode_sync(f)) {
    on_sync(now, out);
    return;
  }
  for (auto& p : rpdo_) {
    if ((p.cob_id & kCobIdInvalid) || f.id != (p.cob_id & kMaxStandardId)) continue;
    if (p.type <= 240) {
      p.pending = f;
      p.has_pending = true;
    } else {
      apply_rpdo(p, f, out);
    }
  }
}

void SimDrive::step(double now, FrameBatch& out) {
  if (boot_pending_) {
    boot_pending_ = false;
    out.push(encode_heartbeat({static_cast<std::uint8_t>(node_), NmtState::kBootUp}));
    nmt_ = NmtState::kPreOperational;
    next_heartbeat_ = now;
  }
  // Automatic transitions (1, 12, 14) and a persisting fault.
  state_ = cia402::drive_transition(state_, controlword_, controlword_, fault_active_, true, options_);
  if (state_ != PowerState::kOperationEnabled) applied_ = 0;
  if (heartbeat_ms_ > 0 && !heartbeat_stopped_ && now >= next_heartbeat_) {
    out.push(encode_heartbeat({static_cast<std::uint8_t>(node_), nmt_}));
    next_heartbeat_ = now + heartbeat_ms_ * 1e-3;
  }
  // Heartbeat consumer: the master silent for longer than its time -> EMCY 0x8130 and fault.
  const double limit = (consumer_ & 0xFFFF) * 1e-3;
  if (consumer_armed_ && now - last_master_heartbeat_ > limit) {
    consumer_armed_ = false;
    fault(now, 0x8130, out);
  }
}

bool SimDrive::object_size(std::uint16_t index, std::uint8_t sub, int& bits, bool& mappable) const {
  mappable = false;
  if (is_dummy(index)) {
    bits = dummy_bits(index);
    mappable = true;
    return sub == 0;
  }
  switch (index) {
    case 0x6040: bits = 16; mappable = true; return sub == 0;
    case 0x6041: bits = 16; mappable = true; return sub == 0;
    case 0x6060: case 0x6061: bits = 8; mappable = true; return sub == 0;
    case 0x6064: case 0x606C: bits = 32; mappable = true; return sub == 0;
    case 0x6071: case 0x6077: bits = 16; mappable = true; return sub == 0;
    case 0x6401: bits = 16; mappable = sub == 1 || sub == 2; return sub == 1 || sub == 2;
    default: return false;
  }
}

std::uint32_t SimDrive::object_value(std::uint16_t index, std::uint8_t sub) const {
  switch (index) {
    case 0x6041: return cia402::encode_statusword(state_);
    case 0x6061: return static_cast<std::uint8_t>(mode_);
    case 0x6064: return static_cast<std::uint32_t>(position_);
    case 0x606C: return static_cast<std::uint32_t>(velocity_);
    case 0x6077: return static_cast<std::uint16_t>(applied_);
    case 0x6401: return static_cast<std::uint16_t>(analogue_[sub == 2 ? 1 : 0]);
    case 0x6040: return controlword_;
    case 0x6071: return static_cast<std::uint16_t>(target_torque_);
    case 0x6060: return static_cast<std::uint8_t>(mode_);
    default: return 0;
  }
}

std::uint32_t SimDrive::sdo_read(std::uint16_t index, std::uint8_t sub, std::uint8_t* out,
                                 std::size_t capacity, std::size_t& size) {
  auto u = [&](std::uint32_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out[i] = static_cast<std::uint8_t>(v >> (8 * i));
    size = static_cast<std::size_t>(bytes);
    return 0u;
  };
  const int k = index & 0xFF;
  if ((index & 0xFF00) == 0x1400 || (index & 0xFF00) == 0x1800 || (index & 0xFF00) == 0x1600 ||
      (index & 0xFF00) == 0x1A00) {
    if (k >= kPdos) return sdo_abort::kNoObject;
    const bool rx = (index & 0xFF00) == 0x1400 || (index & 0xFF00) == 0x1600;
    const Pdo& p = rx ? rpdo_[k] : tpdo_[k];
    if ((index & 0xFF00) == 0x1400 || (index & 0xFF00) == 0x1800) {
      if (sub == 0) return u(2, 1);
      if (sub == 1) return u(p.cob_id, 4);
      if (sub == 2) return u(p.type, 1);
      return sdo_abort::kNoSub;
    }
    if (sub == 0) return u(static_cast<std::uint32_t>(p.map.count), 1);
    if (sub <= kMaxPdoEntries) return u(encode_mapping(p.map.entries[sub - 1]), 4);
    return sdo_abort::kNoSub;
  }
  switch (index) {
    case 0x1000: return sub == 0 ? u(0x00020192, 4) : sdo_abort::kNoSub;
    case 0x1001: return sub == 0 ? u(error_register_, 1) : sdo_abort::kNoSub;
    case 0x1008:
      if (sub != 0) return sdo_abort::kNoSub;
      size = std::min(capacity, params_.name.size());
      for (std::size_t i = 0; i < size; ++i) out[i] = static_cast<std::uint8_t>(params_.name[i]);
      return 0;
    case 0x1016: return sub == 0 ? u(1, 1) : sub == 1 ? u(consumer_, 4) : sdo_abort::kNoSub;
    case 0x1017: return sub == 0 ? u(heartbeat_ms_, 2) : sdo_abort::kNoSub;
    case 0x1018:
      switch (sub) {
        case 0: return u(4, 1);
        case 1: return u(params_.vendor_id, 4);
        case 2: return u(params_.product_code, 4);
        case 3: return u(params_.revision, 4);
        case 4: return u(params_.serial, 4);
        default: return sdo_abort::kNoSub;
      }
    case 0x605A: return sub == 0 ? u(static_cast<std::uint16_t>(options_.quick_stop_option), 2) : sdo_abort::kNoSub;
    case 0x605E: return sub == 0 ? u(static_cast<std::uint16_t>(fault_reaction_), 2) : sdo_abort::kNoSub;
    case 0x6072: return sub == 0 ? u(max_torque_, 2) : sdo_abort::kNoSub;
    case 0x6076: return sub == 0 ? u(rated_torque_, 4) : sdo_abort::kNoSub;
    case 0x6401: if (sub == 0) return u(2, 1); break;
    default: break;
  }
  int bits = 0;
  bool mappable = false;
  if (is_dummy(index)) return sdo_abort::kUnsupportedAccess;
  if (!object_size(index, sub, bits, mappable)) {
    return object_size(index, 0, bits, mappable) || index == 0x6401 ? sdo_abort::kNoSub : sdo_abort::kNoObject;
  }
  return u(object_value(index, sub), bits / 8);
}

std::uint32_t SimDrive::sdo_write(std::uint16_t index, std::uint8_t sub, const std::uint8_t* data,
                                  std::size_t size) {
  if (abort_code_ && index == abort_index_ && sub == abort_sub_) {
    const std::uint32_t code = abort_code_;
    abort_code_ = 0;
    return code;
  }
  auto value = [&](std::size_t want, std::uint32_t& v) -> std::uint32_t {
    if (size != want) return size > want ? sdo_abort::kLengthHigh : sdo_abort::kLengthLow;
    v = 0;
    for (std::size_t i = 0; i < size; ++i) v |= static_cast<std::uint32_t>(data[i]) << (8 * i);
    return 0;
  };
  std::uint32_t v = 0;
  const int k = index & 0xFF;
  const std::uint16_t group = index & 0xFF00;
  if (group == 0x1400 || group == 0x1800) {
    if (k >= kPdos) return sdo_abort::kNoObject;
    Pdo& p = group == 0x1400 ? rpdo_[k] : tpdo_[k];
    if (sub == 0) return sdo_abort::kReadOnly;
    if (sub == 1) {
      if (const auto c = value(4, v)) return c;
      // A valid PDO's identifier cannot change while it stays valid (CiA 301).
      const bool valid_now = !(p.cob_id & kCobIdInvalid), valid_new = !(v & kCobIdInvalid);
      if (valid_now && valid_new && (v & kMaxStandardId) != (p.cob_id & kMaxStandardId)) return sdo_abort::kValue;
      if ((v & 0x3FFFF800u) != 0) return sdo_abort::kValue;  // 29-bit ids are not supported
      if (valid_new && !p.map.valid()) return sdo_abort::kParameterIncompatible;
      p.cob_id = v;
      p.sync_count = 0;
      return 0;
    }
    if (sub == 2) {
      if (const auto c = value(1, v)) return c;
      if (v > 240 && v < 0xFE) return sdo_abort::kValue;
      p.type = static_cast<std::uint8_t>(v);
      return 0;
    }
    return sdo_abort::kNoSub;
  }
  if (group == 0x1600 || group == 0x1A00) {
    if (k >= kPdos) return sdo_abort::kNoObject;
    const bool rx = group == 0x1600;
    Pdo& p = rx ? rpdo_[k] : tpdo_[k];
    const bool valid = !(p.cob_id & kCobIdInvalid);
    if (sub == 0) {
      if (const auto c = value(1, v)) return c;
      if (valid) return sdo_abort::kUnsupportedAccess;
      if (v > kMaxPdoEntries) return sdo_abort::kValueHigh;
      PdoMapping m = p.map;
      m.count = static_cast<int>(v);
      if (m.bits() > 64) return sdo_abort::kPdoLength;
      p.map.count = m.count;
      return 0;
    }
    if (sub > kMaxPdoEntries) return sdo_abort::kNoSub;
    if (const auto c = value(4, v)) return c;
    // The remap order: the PDO invalid and sub0 = 0 before any entry changes.
    if (valid || p.map.count != 0) return sdo_abort::kUnsupportedAccess;
    const PdoEntry e = decode_mapping(v);
    int bits = 0;
    bool mappable = false;
    const bool exists = object_size(e.index, e.sub, bits, mappable);
    const bool direction_ok =
        rx ? (is_dummy(e.index) || e.index == 0x6040 || e.index == 0x6060 || e.index == 0x6071)
           : !is_dummy(e.index) && e.index != 0x6040 && e.index != 0x6071 && e.index != 0x6060;
    if (!exists) {
      // An object of the dictionary that is not mappable, or none at all.
      std::uint8_t tmp[kMaxPdoEntries * 4 + 256];
      std::size_t n = 0;
      return sdo_read(e.index, e.sub, tmp, sizeof tmp, n) == 0 ? sdo_abort::kNotMappable : sdo_abort::kNoObject;
    }
    if (!mappable || !direction_ok || bits != e.bits) return sdo_abort::kNotMappable;
    p.map.entries[sub - 1] = e;
    return 0;
  }
  switch (index) {
    case 0x1000: case 0x1001: case 0x1008: case 0x1018: case 0x6041: case 0x6061: case 0x6064:
    case 0x606C: case 0x6077: case 0x6401:
      return sdo_abort::kReadOnly;
    case 0x1016:
      if (sub == 0) return sdo_abort::kReadOnly;
      if (sub != 1) return sdo_abort::kNoSub;
      if (const auto c = value(4, v)) return c;
      consumer_ = v;
      consumer_armed_ = false;
      return 0;
    case 0x1017:
      if (const auto c = value(2, v)) return c;
      heartbeat_ms_ = static_cast<std::uint16_t>(v);
      return 0;
    case 0x6040: {
      if (const auto c = value(2, v)) return c;
      FrameBatch ignored;
      apply_controlword(static_cast<std::uint16_t>(v), ignored);
      return 0;
    }
    case 0x605A:
      if (const auto c = value(2, v)) return c;
      if (static_cast<std::int16_t>(v) < 0 || static_cast<std::int16_t>(v) > 8) return sdo_abort::kValue;
      options_.quick_stop_option = static_cast<std::int16_t>(v);
      return 0;
    case 0x605E:
      if (const auto c = value(2, v)) return c;
      if (static_cast<std::int16_t>(v) < 0 || static_cast<std::int16_t>(v) > 4) return sdo_abort::kValue;
      fault_reaction_ = static_cast<std::int16_t>(v);
      return 0;
    case 0x6060:
      if (const auto c = value(1, v)) return c;
      // CST only: the simulated drive has no position or velocity loop.
      if (static_cast<std::int8_t>(v) != cia402::kModeCyclicSynchronousTorque && v != 0) return sdo_abort::kValue;
      mode_ = static_cast<std::int8_t>(v);
      return 0;
    case 0x6071:
      if (const auto c = value(2, v)) return c;
      target_torque_ = static_cast<std::int16_t>(v);
      return 0;
    case 0x6072:
      if (const auto c = value(2, v)) return c;
      max_torque_ = static_cast<std::uint16_t>(v);
      return 0;
    case 0x6076:
      if (const auto c = value(4, v)) return c;
      if (v == 0) return sdo_abort::kValueLow;
      rated_torque_ = v;
      return 0;
    default:
      return is_dummy(index) ? sdo_abort::kUnsupportedAccess : sdo_abort::kNoObject;
  }
}

}  // namespace armrehab::can
