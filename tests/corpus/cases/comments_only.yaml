# nothing here

   
# still nothing
