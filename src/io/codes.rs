//! The V+ status values of I/O operations, as `IOSTAT` and `GETC` report them (V+ Language
//! Reference Guide, IOSTAT and Appendix B). Their `$ERROR` texts are in
//! [`crate::interp::functions::messages`].

/// The operation completed.
pub const SUCCESS: i32 = 1;
/// The operation has not completed yet (a no-wait write in progress, a pending connect).
pub const NOT_COMPLETE: i32 = 0;
/// *Network connection opened*: a client connected to a server (READ returns its handle).
pub const CONNECTION_OPENED: i32 = 100;
/// *Network connection closed*: a client of a server disconnected.
pub const CONNECTION_CLOSED: i32 = 101;

/// *String variable overflow*: a record longer than READ's string variables hold.
pub const STRING_OVERFLOW: i32 = -416;
/// *Illegal value*.
pub const ILLEGAL_VALUE: i32 = -402;
/// *Invalid qualifier*: an FOPEN attribute RPL does not know.
pub const INVALID_QUALIFIER: i32 = -476;
/// *File already exists* (FOPENW).
pub const FILE_EXISTS: i32 = -500;
/// *Nonexistent file*.
pub const NONEXISTENT_FILE: i32 = -501;
/// *Illegal I/O device command*: the device does not do that.
pub const ILLEGAL_COMMAND: i32 = -502;
/// *Device full*: a file grew beyond RPL's cap.
pub const DEVICE_FULL: i32 = -503;
/// *Unexpected end of file*.
pub const END_OF_FILE: i32 = -504;
/// *File already open*.
pub const FILE_ALREADY_OPEN: i32 = -506;
/// *I/O communication error*: the host's file system or network failed otherwise.
pub const COMMUNICATION_ERROR: i32 = -507;
/// *Device not ready*.
pub const DEVICE_NOT_READY: i32 = -508;
/// *File not opened*.
pub const FILE_NOT_OPENED: i32 = -513;
/// *File or subdirectory name error*.
pub const NAME_ERROR: i32 = -514;
/// *Already attached to logical unit*.
pub const ALREADY_ATTACHED: i32 = -515;
/// *Not attached to logical unit*.
pub const NOT_ATTACHED: i32 = -516;
/// *I/O queue full*: more output queued than the peer takes.
pub const IO_QUEUE_FULL: i32 = -517;
/// *No data received* (a no-wait READ or GETC with nothing to return).
pub const NO_DATA: i32 = -526;
/// *Illegal user LUN specified*.
pub const ILLEGAL_LUN: i32 = -527;
/// *Illegal record length*.
pub const ILLEGAL_RECORD_LENGTH: i32 = -528;
/// *Output record too long*: more than 512 characters in one WRITE.
pub const RECORD_TOO_LONG: i32 = -529;
/// *Protection error*: outside the sandbox (a symbolic link), a host the policy does not
/// allow, a port the host refuses.
pub const PROTECTION_ERROR: i32 = -530;
/// *Unknown network node*: a host name that does not resolve.
pub const UNKNOWN_NODE: i32 = -537;
/// *No matching connection*: nothing listens at the address (connection refused).
pub const NO_MATCHING_CONNECTION: i32 = -539;
/// *Invalid connection specified*: a client handle that is not one.
pub const INVALID_CONNECTION: i32 = -540;
/// *Nonexistent subdirectory*.
pub const NONEXISTENT_SUBDIRECTORY: i32 = -545;
/// *Out of network resources*: the local port is already in use.
pub const OUT_OF_NETWORK_RESOURCES: i32 = -559;
/// *Network timeout*: a connection attempt got no answer in time.
pub const NETWORK_TIMEOUT: i32 = -562;
/// *Network connection terminated*: the other end closed (or reset) the connection.
pub const CONNECTION_TERMINATED: i32 = -565;
/// *Not a directory*.
pub const NOT_A_DIRECTORY: i32 = -567;
/// *Is a directory*.
pub const IS_A_DIRECTORY: i32 = -568;
/// *Directory not empty*.
pub const DIRECTORY_NOT_EMPTY: i32 = -571;

/// The longest record a READ or WRITE transfers (V+: 512 characters).
pub const MAX_RECORD: usize = 512;
/// The longest V+ string: a READ fills string variables 128 bytes at a time.
pub const STRING_CHUNK: usize = 128;
/// Ctrl+Z, the logical end of a variable-length record file.
pub const CTRL_Z: u8 = 26;
