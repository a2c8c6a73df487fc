# expect: 3:10: expected a formula or ';' to end the SYSINIT section, found
SYS: x;
SYSINIT: [] x;
