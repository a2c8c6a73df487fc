# expect: 3:14: expected a number, found 'z'
SYS: y [0,3] z [0,3];
SYSINIT: y = z;
