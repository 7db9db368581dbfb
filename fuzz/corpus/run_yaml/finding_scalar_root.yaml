foprincipal_poin1
odometry:ls
plhesisnan,ÿ1]
