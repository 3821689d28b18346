# coding: punycode
-999
