//! The table of built-in functions (spec section 2).
//!
//! A name followed by `(` in an expression is a function call; it must name a built-in (users
//! cannot define functions, programs are called with `CALL`). An unknown name is reported as
//! `rpl::syntax::unknown_function` with the nearest built-in as help, a V+ function RPL does not
//! provide as `rpl::syntax::unsupported_function`. The call node is kept with `builtin: None`.

macro_rules! builtins {
    ($($variant:ident => $text:literal, $min:literal, $max:expr, $doc:literal;)*) => {
        /// A built-in function.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum Builtin {
            $(
                #[doc = $doc]
                $variant,
            )*
        }

        impl Builtin {
            /// Every built-in, in table order.
            pub const ALL: &'static [Builtin] = &[$(Builtin::$variant,)*];

            /// The canonical spelling, prefix included.
            pub const fn name(self) -> &'static str {
                match self {
                    $(Builtin::$variant => $text,)*
                }
            }

            /// Allowed argument counts: minimum and maximum (`None` = any number).
            pub const fn arity(self) -> (usize, Option<usize>) {
                match self {
                    $(Builtin::$variant => ($min, $max),)*
                }
            }

            /// Its usage and what it gives, one line (editors' hover and completion).
            pub const fn doc(self) -> &'static str {
                match self {
                    $(Builtin::$variant => $doc,)*
                }
            }
        }
    };
}

builtins! {
    Sin => "SIN", 1, Some(1), "`SIN(deg)`";
    Cos => "COS", 1, Some(1), "`COS(deg)`";
    Tan => "TAN", 1, Some(1), "`TAN(deg)`";
    Asin => "ASIN", 1, Some(1), "`ASIN(x)`, degrees";
    Acos => "ACOS", 1, Some(1), "`ACOS(x)`, degrees";
    Atan2 => "ATAN2", 2, Some(2), "`ATAN2(y, x)`, degrees";
    Sqrt => "SQRT", 1, Some(1), "`SQRT(x)`";
    Abs => "ABS", 1, Some(1), "`ABS(x)`";
    Int => "INT", 1, Some(1), "`INT(x)`: integer part";
    Min => "MIN", 2, None, "`MIN(a, b, ...)`";
    Max => "MAX", 2, None, "`MAX(a, b, ...)`";
    Mod => "MOD", 2, Some(2), "`MOD(a, b)`: remainder (also the operator `a MOD b`)";
    Random => "RANDOM", 0, Some(0), "`RANDOM`: a pseudo-random number in [0, 1)";
    Here => "HERE", 0, Some(0), "`HERE`: the current transformation";
    Trans => "TRANS", 0, Some(6), "`TRANS(x, y, z, yaw, pitch, roll)`: V+ ZYZ' angles";
    Rpy => "RPY", 0, Some(6), "`RPY(x, y, z, rx, ry, rz)`: R = Rz·Ry·Rx";
    Rx => "RX", 1, Some(1), "`RX(deg)`: rotation about X";
    Ry => "RY", 1, Some(1), "`RY(deg)`: rotation about Y";
    Rz => "RZ", 1, Some(1), "`RZ(deg)`: rotation about Z";
    Null => "NULL", 0, Some(0), "`NULL`: the identity transformation";
    Shift => "SHIFT", 1, Some(4), "`SHIFT(t BY dx, dy, dz)`: t moved along the world axes";
    Inverse => "INVERSE", 1, Some(1), "`INVERSE(t)`";
    Frame => "FRAME", 4, Some(4), "`FRAME(p1, p2, p3, origin)`";
    Distance => "DISTANCE", 2, Some(2), "`DISTANCE(a, b)`, mm";
    Dx => "DX", 1, Some(1), "`DX(t)`";
    Dy => "DY", 1, Some(1), "`DY(t)`";
    Dz => "DZ", 1, Some(1), "`DZ(t)`";
    PPoint => "#PPOINT", 1, None, "`#PPOINT(j1, ..., jn)`: a precision point";
    Sig => "SIG", 1, None, "`SIG(n, ...)`: true when all signals are on (`-n` = off)";
    Timer => "TIMER", 1, Some(1), "`TIMER(n)`, seconds";
    Speed => "SPEED", 1, Some(1), "`SPEED(1|2)`: monitor or program speed";
    Defined => "DEFINED", 1, Some(1), "`DEFINED(x)`";
    Hand => "HAND", 0, Some(0), "`HAND()`: jaw opening, mm";
    Held => "HELD", 0, Some(0), "`HELD()`: true while the gripper holds a part";
    Force => "FORCE", 0, Some(0), "`FORCE()`: tool-z force, N";
    Proximity => "PROXIMITY", 0, Some(0), "`PROXIMITY()`: distance along the tool z to the nearest surface, mm";
    Triggered => "TRIGGERED", 0, Some(0), "`TRIGGERED()`: did the last UNTIL fire";
    Encode => "$ENCODE", 0, None, "`$ENCODE(items)`: a string from values";
    Chr => "$CHR", 1, Some(1), "`$CHR(n)`";
    Len => "LEN", 1, Some(1), "`LEN($s)`";
    Mid => "$MID", 3, Some(3), "`$MID($s, i, n)`";
    Val => "VAL", 1, Some(1), "`VAL($s)`";
    Accel => "ACCEL", 1, Some(1), "`ACCEL(select)`: 0 profile, 1 acceleration, 2 deceleration, 3 and 4 their maxima (percent)";
    IntB => "INTB", 1, Some(2), "`INTB($s, first)`: two bytes as a signed 16-bit integer, most significant first";
    IntBStr => "$INTB", 1, Some(1), "`$INTB(x)`: the low 16 bits of INT(x) as two bytes";
    LngB => "LNGB", 1, Some(2), "`LNGB($s, first)`: four bytes as a signed 32-bit integer";
    LngBStr => "$LNGB", 1, Some(1), "`$LNGB(x)`: the low 32 bits of INT(x) as four bytes";
    FltB => "FLTB", 1, Some(2), "`FLTB($s, first)`: four bytes as an IEEE single-precision number";
    FltBStr => "$FLTB", 1, Some(1), "`$FLTB(x)`: x as four bytes, IEEE single precision";
    DblB => "DBLB", 1, Some(2), "`DBLB($s, first)`: eight bytes as an IEEE double-precision number";
    DblBStr => "$DBLB", 1, Some(1), "`$DBLB(x)`: x as eight bytes, IEEE double precision";
    ErrorText => "$ERROR", 1, Some(1), "`$ERROR(code)`: the V+ message of an error code";
    Error => "ERROR", 0, Some(2), "`ERROR(task, select)`: the V+ code of the task's latest error (-1 or omitted: this task)";
    Time => "$TIME", 0, Some(2), "`$TIME(date, time)`: date and time as `dd-mmm-yy hh:mm:ss`";
    Last => "LAST", 1, Some(1), "`LAST(a[])`: the highest index of the array with a defined element, -1 if none";
    Decode => "$DECODE", 2, Some(3), "`$DECODE($var, $breaks, mode)`: takes the leading substring off $var and returns it";
    Task => "TASK", 0, Some(2), "`TASK(select, task)`: 0 this task's number, 1 a task's state (4 executing), 2 its status bits (2: robot attached)";
    Status => "STATUS", 1, Some(1), "`STATUS($program)`: -1 not executing, -2 not defined, -4 not executable, -5 executing; \"\" this task's number";
    GetEvent => "GET.EVENT", 0, Some(1), "`GET.EVENT(task)`: 1 when the task's event is set";
    Priority => "PRIORITY", 0, Some(0), "`PRIORITY()`: the program priority (LOCK)";
    State => "STATE", 1, Some(1), "`STATE(select)`: 1 the robot's state (7 under program control, 2 power off, 8 not calibrated), 2 the motion's, 9 its time left, 10 its percentage done";
    Switch => "SWITCH", 1, Some(1), "`SWITCH(name)`: TRUE when the system switch is enabled";
    Parameter => "PARAMETER", 1, Some(1), "`PARAMETER(name)`: the system parameter's value";
    IoStat => "IOSTAT", 1, Some(2), "`IOSTAT(lun)`: the status of the last I/O on a logical unit (ATTACH: 1 attached, 0 pending, -602 robot held by another task)";
}

/// V+ functions a pasted program may use that RPL does not provide.
pub const UNSUPPORTED_FUNCTIONS: &[&str] = &["GETC", "$TRUNCATE", "ID", "PENDANT"];

impl Builtin {
    /// The built-in spelled `name` (any case, prefix included).
    pub fn lookup(name: &str) -> Option<Builtin> {
        Builtin::ALL
            .iter()
            .copied()
            .find(|builtin| builtin.name().eq_ignore_ascii_case(name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookup_ignores_case_and_keeps_prefixes() {
        assert_eq!(Builtin::lookup("sin"), Some(Builtin::Sin));
        assert_eq!(Builtin::lookup("#ppoint"), Some(Builtin::PPoint));
        assert_eq!(Builtin::lookup("$Mid"), Some(Builtin::Mid));
        assert_eq!(Builtin::lookup("MID"), None);
        assert_eq!(Builtin::lookup("STATE"), Some(Builtin::State));
        assert_eq!(Builtin::lookup("PENDANT"), None);
    }
}
