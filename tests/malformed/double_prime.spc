# expect: 3:16: expected a comparison such as '= 3', an operator or ';' to
SYS: x;
SYSTRANS: [] x'';
