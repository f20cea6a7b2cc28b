//! The SII EEPROM interface of an ESC (ETG.1000.4, 6.4.3): the MainDevice writes a word
//! address to 0x0504 and a command to the control/status register 0x0502; a read puts 8
//! bytes from that word on into 0x0508, a write stores the word at 0x0508 (with write
//! access enabled). The emulated EEPROM answers at once: busy is never seen set.

/// Control/status register (u16).
pub const CONTROL: usize = 0x0502;
/// Word address (u32).
pub const ADDRESS: usize = 0x0504;
/// Data (8 bytes read, 2 written).
pub const DATA: usize = 0x0508;

/// Byte 0 bit 0: write access enabled.
const WRITE_ACCESS: u8 = 0x01;
/// Byte 0 bit 6: reads give 8 bytes (a property of the ESC).
const READ_8_BYTES: u8 = 0x40;
/// Byte 1: the commands and the error the ESC reports.
const READ: u8 = 0x01;
const WRITE: u8 = 0x02;
const RELOAD: u8 = 0x04;
const COMMAND_ERROR: u8 = 0x20;

/// The control register after power-on.
pub fn power_on(registers: &mut [u8]) {
    registers[CONTROL] = READ_8_BYTES;
    registers[CONTROL + 1] = 0;
}

/// Carries out the command just written to the control register on `eeprom`.
pub fn command(registers: &mut [u8], eeprom: &mut [u8]) {
    let commands = registers[CONTROL + 1];
    let word = u32::from_le_bytes(registers[ADDRESS..ADDRESS + 4].try_into().expect("4 bytes"));
    let at = word as usize * 2;
    let mut error = false;
    if commands & READ != 0 {
        for (i, byte) in registers[DATA..DATA + 8].iter_mut().enumerate() {
            // Beyond the EEPROM: erased.
            *byte = eeprom.get(at + i).copied().unwrap_or(0xFF);
        }
    } else if commands & WRITE != 0 {
        match eeprom.get_mut(at..at + 2) {
            Some(target) if registers[CONTROL] & WRITE_ACCESS != 0 => {
                target.copy_from_slice(&registers[DATA..DATA + 2]);
            }
            _ => error = true,
        }
    }
    // Commands complete at once; the read-size bit is the ESC's own.
    registers[CONTROL] = (registers[CONTROL] & WRITE_ACCESS) | READ_8_BYTES;
    registers[CONTROL + 1] = if error { COMMAND_ERROR } else { 0 } & !(READ | WRITE | RELOAD);
}
